#pragma once
// Crash-isolated worker processes for a long-running server, in the manner of `photohead
// batch`: a worker that crashes or overruns its time limit fails its job with a code
// (WORKER_CRASHED, JOB_TIMEOUT) and is replaced; the server process is never at risk.
//
// Jobs arrive one at a time rather than as a known list, so a supervisor process owns the
// workers: it is forked once when the pool starts, before the caller starts any thread, and
// forks (and re-forks) the workers from its own single thread. Forking from the multi-threaded
// server itself could copy a lock another thread holds.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "services/batch.h"

namespace ph {

struct WorkerPoolOptions {
  int workers = 1;               // worker processes, 1..64
  double job_timeout_s = 900.0;  // a job running longer is killed with JOB_TIMEOUT; > 0
  int jobs_per_worker = 200;     // a worker is replaced after this many jobs (flat memory)

  Status check() const;
};

// What a worker reports; every event names its job.
struct WorkerEvent {
  int64_t job_id = 0;
  bool done = false;                // false: a stage update
  std::string stage;                // when !done
  ErrorCode code = ErrorCode::kOk;  // when done
  std::string message;
  double quality = 0.0;
  double seconds = 0.0;
};

class WorkerPool {
 public:
  // Forks the supervisor. Call before the process starts threads. `builder` runs inside the
  // workers; the objects it captures are shared copy-on-write. Errors: INVALID_ARGUMENT,
  // INTERNAL (fork or pipe failed).
  static Expected<std::unique_ptr<WorkerPool>> start(const WorkerPoolOptions& options,
                                                     HeadBuilder builder);
  ~WorkerPool();  // stops the supervisor and its workers
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues a job in the supervisor. Thread-safe.
  Status submit(int64_t job_id, const BatchJob& job, const std::filesystem::path& out_dir);
  // The next event, waiting at most timeout_ms; nullopt on timeout or after wake(). One reader
  // thread only.
  std::optional<WorkerEvent> next(int timeout_ms);
  // Makes a next() that is waiting (or the next one to wait) return at once, so that its caller
  // can hand a newly queued job to an idle worker without waiting out the timeout. Thread-safe.
  void wake();
  int workers() const;

 private:
  WorkerPool();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ph
