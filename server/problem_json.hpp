#pragma once
// Errors as RFC 9457 problem details (application/problem+json). Handlers throw HttpError; the one
// exception mapper in http_api.cpp turns any exception into a problem response.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/validation.hpp"

namespace millkin::server {

// Problem types. OGC API - Processes defines the first three; the rest are millkin's own.
namespace problem {
inline constexpr const char* kNoSuchProcess = "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/no-such-process";
inline constexpr const char* kNoSuchJob = "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/no-such-job";
inline constexpr const char* kResultNotReady = "http://www.opengis.net/def/exceptions/ogcapi-processes-1/1.0/result-not-ready";
inline constexpr const char* kInvalidInput = "urn:millkin:problem:invalid-input";
inline constexpr const char* kMalformedJson = "urn:millkin:problem:malformed-json";
inline constexpr const char* kInvalidParameter = "urn:millkin:problem:invalid-parameter";
inline constexpr const char* kUnsupportedMediaType = "urn:millkin:problem:unsupported-media-type";
inline constexpr const char* kPayloadTooLarge = "urn:millkin:problem:payload-too-large";
inline constexpr const char* kLengthRequired = "urn:millkin:problem:length-required";
inline constexpr const char* kUnauthorized = "urn:millkin:problem:unauthorized";
inline constexpr const char* kQueueFull = "urn:millkin:problem:queue-full";
inline constexpr const char* kIdempotencyKeyReused = "urn:millkin:problem:idempotency-key-reused";
inline constexpr const char* kIdempotencyInProgress = "urn:millkin:problem:idempotency-request-in-progress";
inline constexpr const char* kJobFailed = "urn:millkin:problem:job-failed";
inline constexpr const char* kStorageFull = "urn:millkin:problem:storage-full";
inline constexpr const char* kResultMissing = "urn:millkin:problem:result-file-missing";
inline constexpr const char* kNotFound = "urn:millkin:problem:not-found";
inline constexpr const char* kMethodNotAllowed = "urn:millkin:problem:method-not-allowed";
inline constexpr const char* kInternal = "urn:millkin:problem:internal-error";
}  // namespace problem

class HttpError : public std::runtime_error {
 public:
  HttpError(int status, std::string type, std::string title, std::string detail,
            std::vector<FieldError> errors = {}, std::vector<std::pair<std::string, std::string>> headers = {})
      : std::runtime_error(detail), status_(status), type_(std::move(type)), title_(std::move(title)),
        errors_(std::move(errors)), headers_(std::move(headers)) {}

  int status() const { return status_; }
  const std::vector<std::pair<std::string, std::string>>& headers() const { return headers_; }
  nlohmann::json body(const std::string& instance) const;

 private:
  int status_;
  std::string type_, title_;
  std::vector<FieldError> errors_;
  std::vector<std::pair<std::string, std::string>> headers_;
};

}  // namespace millkin::server
