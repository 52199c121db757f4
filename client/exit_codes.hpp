#pragma once
// The millkin CLI's exit codes: scripts may rely on them (documented in docs/server.md and --help).
namespace millkin::client {

enum ExitCode : int {
  kOk = 0,
  kJobUnsuccessful = 1,  // the job ended failed or dismissed
  kUsage = 2,            // bad command line
  kInvalidInput = 3,     // the server refused the spec (400, 413, 415, 422)
  kNotFound = 4,         // no such process or job, or no results (404, 410)
  kUnreachable = 5,      // no answer from the server
  kUnauthorized = 6,     // missing or wrong token (401)
  kServerError = 7,      // the server is busy (503) or failed (5xx), or an unexpected answer
  kTimedOut = 8,         // wait gave up
  kLocalFile = 9,        // a local file could not be read or written
};

}  // namespace millkin::client
