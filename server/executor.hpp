#pragma once
// Where accepted jobs run. The HTTP layer and the store only see this interface, so a cluster back end
// (a Slurm executor that sbatch-es `millkin-server --run-job ID` against the same data directory and
// scancel-s on cancel) can replace the local pool without any change to the API. See docs/server.md.
#include <cstddef>
#include <string>

namespace millkin::server {

class Executor {
 public:
  virtual ~Executor() = default;
  // Takes one slot of the bounded queue, or returns false when it is full (the API answers 503).
  virtual bool try_reserve() = 0;
  virtual void release_reservation() = 0;
  // Queues an accepted job on a slot taken with try_reserve().
  virtual void submit(const std::string& job_id) = 0;
  // Queues a job recovered at start-up; it was accepted before, so it never counts against the limit.
  virtual void resume(const std::string& job_id) = 0;
  // Asks a queued or running job to stop; the engine stops cooperatively at its next safe point.
  virtual void cancel(const std::string& job_id) = 0;
  virtual std::size_t queued() const = 0;
  virtual std::size_t running() const = 0;
  virtual std::size_t capacity() const = 0;  // queue limit
  virtual std::size_t workers() const = 0;
  // Stops taking jobs; running ones are interrupted and left to run again at the next start.
  virtual void stop() = 0;
};

}  // namespace millkin::server
