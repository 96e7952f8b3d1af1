#include "services/worker_pool.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <vector>

#include "services/internal/fd_io.h"

namespace ph {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

// Reads what is there and returns the complete lines; false on end of file or error.
bool readLines(int fd, std::string& buffer, std::vector<std::string>& lines) {
  char buf[8192];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n < 0 && errno == EINTR) return true;
  if (n <= 0) return false;
  buffer.append(buf, size_t(n));
  size_t nl;
  while ((nl = buffer.find('\n')) != std::string::npos) {
    lines.push_back(buffer.substr(0, nl));
    buffer.erase(0, nl + 1);
  }
  return true;
}

ErrorCode codeFromName(const std::string& name) {
  for (int c = 0; c < 100; ++c)
    if (errorCodeName(ErrorCode(c)) == name) return ErrorCode(c);
  return ErrorCode::kInternal;
}

std::string doneLine(int64_t job, ErrorCode code, const std::string& message, double seconds) {
  return Json{{"job", job},
              {"event", "done"},
              {"code", std::string(errorCodeName(code))},
              {"message", message},
              {"seconds", seconds}}
             .dump() +
         "\n";
}

// Inside a worker: one JSON job per input line, stage and done lines out.
[[noreturn]] void workerMain(int in_fd, int out_fd, const HeadBuilder& builder) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  std::string buffer;
  std::vector<std::string> lines;
  while (readLines(in_fd, buffer, lines)) {
    for (const std::string& line : lines) {
      const Json spec = Json::parse(line, nullptr, false);
      if (spec.is_discarded()) continue;
      const int64_t id = spec.value("job", int64_t(0));
      const auto start = Clock::now();
      BatchJob job{spec.value("id", ""), spec.value("front", ""), spec.value("profile", ""),
                   spec.value("landmarks", "")};
      const fs::path dir = spec.value("out_dir", "");
      // Stage lines go out as the builder reports them; the supervisor passes them on in order,
      // ahead of the job's done line.
      job.on_stage = [id, out_fd](std::string_view stage) {
        writeAll(
            out_fd,
            Json{{"job", id}, {"event", "stage"}, {"stage", std::string(stage)}}.dump() + "\n");
      };
      Json msg;
      try {
        std::error_code ec;
        fs::create_directories(dir, ec);
        auto outcome = builder(job, dir);
        const double s = std::chrono::duration<double>(Clock::now() - start).count();
        if (outcome) {
          msg = Json::parse(doneLine(id, ErrorCode::kOk, "", s));
          msg["quality"] = outcome->quality;
        } else {
          msg = Json::parse(doneLine(id, outcome.error().code, outcome.error().message, s));
        }
      } catch (const std::exception& e) {
        msg = Json::parse(
            doneLine(id, ErrorCode::kInternal, std::string("exception: ") + e.what(), 0.0));
      }
      if (!writeAll(out_fd, msg.dump() + "\n")) ::_exit(0);
    }
    lines.clear();
  }
  ::_exit(0);
}

struct Worker {
  pid_t pid = -1;
  int to = -1;
  int from = -1;
  int64_t job = 0;  // in flight, 0 when idle
  Clock::time_point started;
  int done = 0;
  std::string buffer;
};

// The supervisor: owns the workers, queues jobs, enforces the time limit.
class Supervisor {
 public:
  Supervisor(int in_fd, int out_fd, const WorkerPoolOptions& o, const HeadBuilder& b)
      : in_(in_fd), out_(out_fd), options_(o), builder_(b) {}

  [[noreturn]] void run() {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::signal(SIGPIPE, SIG_IGN);
    workers_.resize(size_t(options_.workers));
    // Workers start now rather than at their first job, so a job never waits for a fork.
    for (auto& w : workers_) (void)spawn(w);
    for (;;) {
      dispatch();
      std::vector<pollfd> fds{{in_, POLLIN, 0}};
      for (auto& w : workers_) fds.push_back({w.from, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), 100) < 0 && errno != EINTR) break;
      if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
        std::vector<std::string> lines;
        if (!readLines(in_, in_buffer_, lines)) break;  // the server is gone
        for (auto& l : lines) pending_.push_back(std::move(l));
      }
      for (size_t k = 0; k < workers_.size(); ++k)
        if (workers_[k].from >= 0 && (fds[k + 1].revents & (POLLIN | POLLHUP | POLLERR)))
          readWorker(workers_[k]);
      enforceTimeLimit();
    }
    for (auto& w : workers_) kill(w);
    ::_exit(0);
  }

 private:
  void dispatch() {
    for (auto& w : workers_) {
      if (pending_.empty()) return;
      if (w.job != 0) continue;
      if (w.pid > 0 && w.done >= options_.jobs_per_worker) kill(w);
      if (w.pid < 0 && !spawn(w)) return;
      const std::string line = pending_.front();
      pending_.pop_front();
      const Json spec = Json::parse(line, nullptr, false);
      w.job = spec.is_discarded() ? -1 : spec.value("job", int64_t(-1));
      w.started = Clock::now();
      if (!writeAll(w.to, line + "\n")) {
        fail(w, ErrorCode::kWorkerCrashed, describeDeathAndReset(w));
      }
    }
  }

  bool spawn(Worker& w) {
    int down[2], up[2];
    if (::pipe(down) != 0) return false;
    if (::pipe(up) != 0) {
      ::close(down[0]);
      ::close(down[1]);
      return false;
    }
    const pid_t pid = ::fork();
    if (pid < 0) return false;
    if (pid == 0) {
      ::close(down[1]);
      ::close(up[0]);
      ::close(in_);
      for (const Worker& other : workers_) {
        if (other.to >= 0) ::close(other.to);
        if (other.from >= 0) ::close(other.from);
      }
      workerMain(down[0], up[1], builder_);
    }
    ::close(down[0]);
    ::close(up[1]);
    w = Worker{};
    w.pid = pid;
    w.to = down[1];
    w.from = up[0];
    return true;
  }

  void kill(Worker& w) {
    if (w.pid > 0) ::kill(w.pid, SIGKILL);
    if (w.pid > 0) ::waitpid(w.pid, nullptr, 0);
    closeFds(w);
    w = Worker{};
  }

  static void closeFds(Worker& w) {
    if (w.to >= 0) ::close(w.to);
    if (w.from >= 0) ::close(w.from);
    w.to = w.from = -1;
  }

  std::string describeDeathAndReset(Worker& w) {
    const std::string why = describeDeath(w.pid);
    closeFds(w);
    const int64_t job = w.job;
    w = Worker{};
    w.job = job;  // fail() clears it
    return why;
  }

  void fail(Worker& w, ErrorCode code, const std::string& why) {
    const double s = std::chrono::duration<double>(Clock::now() - w.started).count();
    if (w.job > 0) writeAll(out_, doneLine(w.job, code, why, s));
    w.job = 0;
  }

  void readWorker(Worker& w) {
    std::vector<std::string> lines;
    const bool alive = readLines(w.from, w.buffer, lines);
    for (const auto& line : lines) {
      const Json msg = Json::parse(line, nullptr, false);
      if (msg.is_discarded()) continue;
      writeAll(out_, line + "\n");
      if (msg.value("event", "") == "done") {
        w.job = 0;
        w.done++;
      }
    }
    if (!alive) {
      const std::string why = describeDeathAndReset(w);
      fail(w, ErrorCode::kWorkerCrashed, why);
    }
  }

  void enforceTimeLimit() {
    const auto now = Clock::now();
    for (auto& w : workers_) {
      if (w.job == 0 || w.pid < 0) continue;
      if (std::chrono::duration<double>(now - w.started).count() <= options_.job_timeout_s)
        continue;
      const int64_t job = w.job;
      const auto started = w.started;
      kill(w);
      w.job = job;
      w.started = started;
      char limit[32];
      std::snprintf(limit, sizeof limit, "%.1f", options_.job_timeout_s);
      fail(w, ErrorCode::kJobTimeout,
           std::string("the job ran past its time limit of ") + limit +
               " s; its worker was stopped");
    }
  }

  int in_, out_;
  WorkerPoolOptions options_;
  const HeadBuilder& builder_;
  std::vector<Worker> workers_;
  std::deque<std::string> pending_;
  std::string in_buffer_;
};

}  // namespace

Status WorkerPoolOptions::check() const {
  if (workers < 1 || workers > 64)
    return makeError(ErrorCode::kInvalidArgument, "workers must be 1..64");
  if (!(job_timeout_s > 0))
    return makeError(ErrorCode::kInvalidArgument, "the job time limit must be > 0 s");
  if (jobs_per_worker < 1)
    return makeError(ErrorCode::kInvalidArgument, "jobs_per_worker must be >= 1");
  return {};
}

struct WorkerPool::Impl {
  pid_t supervisor = -1;
  int to = -1;
  int from = -1;
  int wake_r = -1, wake_w = -1;  // a self-pipe that wake() writes and next() polls
  int workers = 1;
  std::mutex write_mu;
  std::string buffer;
  std::deque<WorkerEvent> ready;
};

WorkerPool::WorkerPool() : impl_(std::make_unique<Impl>()) {}

WorkerPool::~WorkerPool() {
  if (impl_->to >= 0) ::close(impl_->to);  // the supervisor sees end of file and exits
  if (impl_->supervisor > 0) {
    for (int i = 0; i < 50; ++i) {
      if (::waitpid(impl_->supervisor, nullptr, WNOHANG) == impl_->supervisor) {
        impl_->supervisor = -1;
        break;
      }
      ::usleep(20'000);
    }
    if (impl_->supervisor > 0) {
      ::kill(impl_->supervisor, SIGKILL);
      ::waitpid(impl_->supervisor, nullptr, 0);
    }
  }
  if (impl_->from >= 0) ::close(impl_->from);
  if (impl_->wake_r >= 0) ::close(impl_->wake_r);
  if (impl_->wake_w >= 0) ::close(impl_->wake_w);
}

Expected<std::unique_ptr<WorkerPool>> WorkerPool::start(const WorkerPoolOptions& options,
                                                        HeadBuilder builder) {
  PH_RETURN_IF_ERROR(options.check());
  int down[2], up[2];
  if (::pipe(down) != 0) return makeError(ErrorCode::kInternal, "pipe failed");
  if (::pipe(up) != 0) return makeError(ErrorCode::kInternal, "pipe failed");
  ::signal(SIGPIPE, SIG_IGN);  // a dead supervisor must not kill the server on write
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0)
    return makeError(ErrorCode::kInternal, std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(down[1]);
    ::close(up[0]);
    Supervisor(down[0], up[1], options, builder).run();
  }
  ::close(down[0]);
  ::close(up[1]);
  std::unique_ptr<WorkerPool> pool(new WorkerPool());
  pool->impl_->supervisor = pid;
  pool->impl_->to = down[1];
  pool->impl_->from = up[0];
  pool->impl_->workers = options.workers;
  int wake[2];
  if (::pipe2(wake, O_NONBLOCK | O_CLOEXEC) != 0)
    return makeError(ErrorCode::kInternal, "pipe failed");
  pool->impl_->wake_r = wake[0];
  pool->impl_->wake_w = wake[1];
  return pool;
}

Status WorkerPool::submit(int64_t job_id, const BatchJob& job, const fs::path& out_dir) {
  Json spec = {{"job", job_id},
               {"id", job.id},
               {"front", job.front.string()},
               {"profile", job.profile.string()},
               {"landmarks", job.landmarks.string()},
               {"out_dir", out_dir.string()}};
  std::lock_guard lock(impl_->write_mu);
  if (!writeAll(impl_->to, spec.dump() + "\n"))
    return makeError(ErrorCode::kInternal, "the worker supervisor is gone");
  return {};
}

std::optional<WorkerEvent> WorkerPool::next(int timeout_ms) {
  if (impl_->ready.empty()) {
    pollfd p[2] = {{impl_->from, POLLIN, 0}, {impl_->wake_r, POLLIN, 0}};
    if (::poll(p, 2, timeout_ms) <= 0) return std::nullopt;
    if (p[1].revents & POLLIN) {
      char drain[64];
      while (::read(impl_->wake_r, drain, sizeof drain) > 0) {
      }
    }
    if (!(p[0].revents & (POLLIN | POLLHUP | POLLERR))) return std::nullopt;
    std::vector<std::string> lines;
    if (!readLines(impl_->from, impl_->buffer, lines)) {
      ::usleep(useconds_t(timeout_ms) * 1000);  // supervisor gone: nothing will come
      return std::nullopt;
    }
    for (const auto& line : lines) {
      const Json m = Json::parse(line, nullptr, false);
      if (m.is_discarded()) continue;
      WorkerEvent e;
      e.job_id = m.value("job", int64_t(0));
      e.done = m.value("event", "") == "done";
      e.stage = m.value("stage", "");
      e.code = e.done ? codeFromName(m.value("code", "INTERNAL")) : ErrorCode::kOk;
      e.message = m.value("message", "");
      e.quality = m.value("quality", 0.0);
      e.seconds = m.value("seconds", 0.0);
      impl_->ready.push_back(std::move(e));
    }
  }
  if (impl_->ready.empty()) return std::nullopt;
  WorkerEvent e = std::move(impl_->ready.front());
  impl_->ready.pop_front();
  return e;
}

void WorkerPool::wake() {
  const char c = 1;
  (void)!::write(impl_->wake_w, &c, 1);  // a full pipe already holds a wake-up
}

int WorkerPool::workers() const { return impl_->workers; }

}  // namespace ph
