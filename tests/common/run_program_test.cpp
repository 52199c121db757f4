// run_program: an argument vector reaches the program word for word, with no shell in between.
#include "common/run_program.hpp"

#include <filesystem>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace millkin {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir() {
  std::random_device rd;
  const fs::path d = fs::temp_directory_path() / ("millkin-run-program-" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

// What a shell would run ( ; $(…) `…` > and quotes) arrives as plain text and runs nothing.
TEST(RunProgram, ArgumentsReachTheProgramLiterally) {
  const fs::path d = fresh_dir();
  const std::string a = "x; touch " + (d / "semicolon").string();
  const std::string b = "$(touch " + (d / "substitution").string() + ")";
  const std::string c = "`touch " + (d / "backquote").string() + "` > " + (d / "redirect").string();
  const std::string q = "it's \"quoted\"\nand two lines";
  const ProgramResult r = run_program({"printf", "[%s]", a, b, c, q});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.output, "[" + a + "][" + b + "][" + c + "][" + q + "]");
  for (const char* f : {"semicolon", "substitution", "backquote", "redirect"}) EXPECT_FALSE(fs::exists(d / f)) << f;
  fs::remove_all(d);
}

TEST(RunProgram, CapturesStdoutAndStderrAndTheExitStatus) {
  const ProgramResult r = run_program({"sh", "-c", "echo out; echo err >&2; exit 3"});
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(r.output, "out\nerr\n");
  EXPECT_EQ(run_program({"sh", "-c", "kill -KILL $$"}).status, 128 + 9);
  EXPECT_EQ(run_program({"cat"}).output, "");  // stdin is /dev/null: nothing to wait for
}

TEST(RunProgram, AProgramThatCannotStartIsAnError) {
  EXPECT_THROW(run_program({}), std::runtime_error);
  EXPECT_THROW(run_program({"/no/such/program"}), std::runtime_error);
  EXPECT_THROW(run_program({"no-such-program-on-the-path"}), std::runtime_error);
  try {
    run_program({"/no/such/program", "x y"});
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/program 'x y'"), std::string::npos) << e.what();
  }
}

TEST(RunProgram, OutputIsCappedAndTheRestDrained) {
  const ProgramResult r = run_program({"head", "-c", "3000000", "/dev/zero"});
  EXPECT_EQ(r.status, 0);  // drained to the end: the program was not stopped by a full pipe
  EXPECT_EQ(r.output.size(), kMaxProgramOutput);
}

TEST(RunProgram, DescribesTheCommandForMessages) {
  EXPECT_EQ(describe_command({"sbatch", "--parsable", "/w/job.sbatch"}), "sbatch --parsable /w/job.sbatch");
  EXPECT_EQ(describe_command({"squeue", "-o", "%i %T %r"}), "squeue -o '%i %T %r'");
  EXPECT_EQ(describe_command({"echo", "it's", ""}), "echo 'it'\\''s' ''");
}

}  // namespace
}  // namespace millkin
