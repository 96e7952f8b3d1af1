#include "services/batch.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/hash.h"
#include "services/internal/fd_io.h"

namespace ph {

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr const char* kDoneFile = ".photohead-done";

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (auto& s : cells) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
  }
  return cells;
}

// Ids become folder names: keep them to a safe alphabet.
bool safeId(const std::string& id) {
  if (id.empty() || id.size() > 128 || id == "." || id == "..") return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

// FNV-1a over the file's bytes: a content fingerprint that survives copies and touches.
void hashFile(const fs::path& path, Fnv1a64* h) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    h->state ^= 0x9e3779b97f4a7c15ULL;  // a missing file hashes unlike any content
    return;
  }
  char buf[1 << 16];
  while (f.read(buf, sizeof buf) || f.gcount() > 0) h->add(buf, size_t(f.gcount()));
}

std::string fingerprint(const BatchJob& job, const std::string& options_fingerprint) {
  Fnv1a64 h;
  hashFile(job.front, &h);
  hashFile(job.profile, &h);
  if (!job.landmarks.empty()) hashFile(job.landmarks, &h);
  h.add(options_fingerprint);
  return h.hex();
}

struct Worker {
  pid_t pid = -1;
  int to_worker = -1;    // parent writes job indices
  int from_worker = -1;  // parent reads one JSON line per finished job
  int current = -1;      // job index in flight, -1 when idle
  int done = 0;
  std::string buffer;
};

// The worker loop: read a job index per line, build it, answer with one JSON line.
[[noreturn]] void workerMain(int in_fd, int out_fd, const std::vector<BatchJob>& jobs,
                             const BatchOptions& options, const HeadBuilder& builder) {
  FILE* in = fdopen(in_fd, "r");
  char line[64];
  while (in && std::fgets(line, sizeof line, in)) {
    const int index = std::atoi(line);
    const BatchJob& job = jobs[size_t(index)];
    const fs::path dir = options.out_dir / job.id;
    const auto start = std::chrono::steady_clock::now();
    Json msg = {{"index", index}};
    try {
      std::error_code ec;
      fs::create_directories(dir, ec);
      fs::remove(dir / kDoneFile, ec);
      auto outcome = builder(job, dir);
      if (outcome.ok()) {
        msg["code"] = "OK";
        msg["quality"] = outcome->quality;
        msg["front_only"] = outcome->front_only;
        std::ofstream(dir / kDoneFile) << Json{
            {"fingerprint", fingerprint(job, options.options_fingerprint)},
            {"quality", outcome->quality},
            {"front_only",
             outcome->front_only}}.dump();
      } else {
        msg["code"] = std::string(errorCodeName(outcome.error().code));
        msg["message"] = outcome.error().message;
      }
    } catch (const std::exception& e) {
      msg["code"] = "INTERNAL";
      msg["message"] = std::string("exception: ") + e.what();
    }
    msg["seconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!writeAll(out_fd, msg.dump() + "\n")) break;
  }
  ::_exit(0);
}

// `siblings` are the parent's ends of the other workers' pipes. A child must close them, or a
// sibling never sees end-of-file on its job pipe and never exits.
Expected<Worker> spawnWorker(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                             const HeadBuilder& builder, const std::vector<Worker>& siblings) {
  int down[2], up[2];
  if (::pipe(down) != 0 || ::pipe(up) != 0) return makeError(ErrorCode::kInternal, "pipe failed");
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0)
    return makeError(ErrorCode::kInternal, std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(down[1]);
    ::close(up[0]);
    for (const Worker& other : siblings) {
      if (other.to_worker >= 0) ::close(other.to_worker);
      if (other.from_worker >= 0) ::close(other.from_worker);
    }
    workerMain(down[0], up[1], jobs, options, builder);
  }
  ::close(down[0]);
  ::close(up[1]);
  Worker w;
  w.pid = pid;
  w.to_worker = down[1];
  w.from_worker = up[0];
  return w;
}

void stopWorker(Worker& w) {
  if (w.to_worker >= 0) ::close(w.to_worker);
  if (w.from_worker >= 0) ::close(w.from_worker);
  int status = 0;
  if (w.pid > 0) ::waitpid(w.pid, &status, 0);
  w = Worker{};
}

void drawProgress(int finished, int total, int failed, double elapsed) {
  const int width = 30;
  const double frac = total ? double(finished) / total : 1.0;
  const int filled = int(std::lround(frac * width));
  const double eta = finished ? elapsed / finished * (total - finished) : 0.0;
  std::cerr << "\r[" << std::string(size_t(filled), '#') << std::string(size_t(width - filled), '.')
            << "] " << finished << "/" << total << " failed " << failed << "  " << std::fixed
            << std::setprecision(1) << elapsed << " s, ETA " << eta << " s   " << std::flush;
}

}  // namespace

Status BatchOptions::check() const {
  if (out_dir.empty())
    return makeError(ErrorCode::kInvalidArgument, "batch needs an output folder");
  if (jobs < 1 || jobs > 64) return makeError(ErrorCode::kInvalidArgument, "--jobs must be 1..64");
  if (jobs_per_worker < 1)
    return makeError(ErrorCode::kInvalidArgument, "jobs_per_worker must be >= 1");
  return {};
}

Expected<std::vector<BatchJob>> readManifest(const fs::path& manifest) {
  std::ifstream f(manifest);
  if (!f) return makeError(ErrorCode::kIoError, "cannot read manifest " + manifest.string());
  std::string line;
  if (!std::getline(f, line))
    return makeError(ErrorCode::kParseError, manifest.string() + " is empty");
  const auto header = splitCsvLine(line);
  int col_id = -1, col_front = -1, col_profile = -1, col_landmarks = -1;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "id") col_id = int(i);
    if (header[i] == "front") col_front = int(i);
    if (header[i] == "profile") col_profile = int(i);
    if (header[i] == "landmarks") col_landmarks = int(i);
  }
  if (col_id < 0 || col_front < 0 || col_profile < 0)
    return makeError(ErrorCode::kParseError,
                     manifest.string() + ": header must name the columns id, front, profile");
  const fs::path base = manifest.has_parent_path() ? manifest.parent_path() : fs::path(".");
  std::vector<BatchJob> jobs;
  std::set<std::string> seen;
  int line_no = 1;
  while (std::getline(f, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = splitCsvLine(line);
    const size_t needed = size_t(std::max({col_id, col_front, col_profile})) + 1;
    const std::string where = manifest.string() + ":" + std::to_string(line_no);
    if (cells.size() < needed)
      return makeError(ErrorCode::kParseError, where + ": too few columns");
    BatchJob job{cells[size_t(col_id)], cells[size_t(col_front)], cells[size_t(col_profile)], {}};
    if (!safeId(job.id))
      return makeError(ErrorCode::kParseError,
                       where + ": id '" + job.id + "' must be 1-128 of [A-Za-z0-9._-]");
    if (!seen.insert(job.id).second)
      return makeError(ErrorCode::kParseError, where + ": duplicate id " + job.id);
    if (job.front.is_relative()) job.front = base / job.front;
    if (job.profile.is_relative()) job.profile = base / job.profile;
    if (col_landmarks >= 0 && size_t(col_landmarks) < cells.size() &&
        !cells[size_t(col_landmarks)].empty()) {
      job.landmarks = cells[size_t(col_landmarks)];
      if (job.landmarks.is_relative()) job.landmarks = base / job.landmarks;
    }
    jobs.push_back(std::move(job));
  }
  return jobs;
}

namespace {

constexpr int kHistogramBins = 10;  // quality histogram bins over [0, 1]

// A built or skipped head's share of the summary's quality histogram and front-only count.
void addHead(const BatchJobResult& r, BatchSummary* summary) {
  const int bin = std::clamp(int(r.quality * kHistogramBins), 0, kHistogramBins - 1);
  summary->quality_histogram[size_t(bin)]++;
  summary->front_only += r.front_only;
}

// Resumption: a head whose done-file carries the same fingerprint is not rebuilt. Fills the
// skipped heads' results; returns the indices of the jobs to build.
std::deque<int> resumeFinished(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                               BatchSummary* summary) {
  std::deque<int> pending;
  for (size_t i = 0; i < jobs.size(); ++i) {
    BatchJobResult& r = summary->results[i];
    r.id = jobs[i].id;
    std::ifstream done(options.out_dir / jobs[i].id / kDoneFile);
    if (done) {
      try {
        const Json j = Json::parse(done);
        if (j.value("fingerprint", "") == fingerprint(jobs[i], options.options_fingerprint)) {
          r.skipped = true;
          r.quality = j.value("quality", 0.0);
          r.front_only = j.value("front_only", false);
          summary->skipped++;
          addHead(r, summary);
          continue;
        }
      } catch (const Json::exception&) {
        // A damaged done-file means the head is rebuilt.
      }
    }
    pending.push_back(int(i));
  }
  return pending;
}

// The parent's side of a batch: hands pending jobs to worker processes, records their
// answers, and replaces workers that die or have built jobs_per_worker heads.
class BatchRun {
 public:
  BatchRun(const std::vector<BatchJob>& jobs, const BatchOptions& options,
           const HeadBuilder& builder, std::deque<int> pending, BatchSummary* summary,
           std::chrono::steady_clock::time_point start)
      : jobs_(jobs),
        options_(options),
        builder_(builder),
        pending_(std::move(pending)),
        summary_(*summary),
        to_build_(int(pending_.size())),
        start_(start) {}

  // Runs until every pending job has an answer. Errors only when no worker can be started.
  Status run() {
    const int n_workers = std::min(options_.jobs, std::max(1, to_build_));
    for (int k = 0; k < n_workers && !pending_.empty(); ++k) {
      auto w = spawnWorker(jobs_, options_, builder_, workers_);
      if (!w.ok()) return w.error();
      workers_.push_back(*w);
    }
    for (auto& w : workers_) dispatch(w);
    while (finished_ < to_build_) {
      std::vector<pollfd> fds;
      for (auto& w : workers_) fds.push_back({w.from_worker, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        break;
      }
      for (size_t k = 0; k < workers_.size(); ++k)
        if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) PH_RETURN_IF_ERROR(service(workers_[k]));
    }
    return {};
  }

  // Stops every worker (they exit at end-of-file on their job pipe).
  void stop() {
    for (auto& w : workers_) stopWorker(w);
  }
  int toBuild() const { return to_build_; }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  void dispatch(Worker& w) {
    if (pending_.empty()) return;
    w.current = pending_.front();
    pending_.pop_front();
    writeAll(w.to_worker, std::to_string(w.current) + "\n");
  }

  void finish(int index, const Json& msg) {
    BatchJobResult& r = summary_.results[size_t(index)];
    const std::string code = msg.value("code", "INTERNAL");
    r.seconds = msg.value("seconds", 0.0);
    if (code == "OK") {
      r.code = ErrorCode::kOk;
      r.quality = msg.value("quality", 0.0);
      r.front_only = msg.value("front_only", false);
      summary_.built++;
      addHead(r, &summary_);
    } else {
      r.code = ErrorCode::kInternal;
      for (int c = 0; c < 100; ++c)
        if (errorCodeName(ErrorCode(c)) == code) r.code = ErrorCode(c);
      r.message = msg.value("message", "");
      summary_.failed++;
      summary_.failed_by_code[code]++;
    }
    ++finished_;
    if (options_.progress) drawProgress(finished_, to_build_, summary_.failed, elapsed());
  }

  Status replace(Worker& w) {
    auto fresh = spawnWorker(jobs_, options_, builder_, workers_);
    if (!fresh.ok()) return fresh.error();
    w = *fresh;
    return {};
  }

  // A worker's pipe is readable: its answers, or end-of-file when it died.
  Status service(Worker& w) {
    char buf[4096];
    const ssize_t n = ::read(w.from_worker, buf, sizeof buf);
    if (n <= 0) return onDeath(w);
    w.buffer.append(buf, size_t(n));
    size_t nl;
    while ((nl = w.buffer.find('\n')) != std::string::npos) {
      const std::string line = w.buffer.substr(0, nl);
      w.buffer.erase(0, nl + 1);
      Json msg = Json::parse(line, nullptr, false);
      finish(msg.is_discarded() ? w.current : msg.value("index", w.current), msg);
      w.current = -1;
      w.done++;
    }
    if (w.current < 0) {
      if (w.done >= options_.jobs_per_worker && !pending_.empty()) {
        stopWorker(w);
        PH_RETURN_IF_ERROR(replace(w));
      }
      dispatch(w);
    }
    return {};
  }

  // EOF or error: the worker died. Record its job and start a replacement.
  Status onDeath(Worker& w) {
    const int lost = w.current;
    const std::string why = describeDeath(w.pid);
    ::close(w.to_worker);
    ::close(w.from_worker);
    w = Worker{};
    if (lost >= 0) finish(lost, Json{{"code", "INTERNAL"}, {"message", why}});
    if (!pending_.empty() || finished_ < to_build_) {
      PH_RETURN_IF_ERROR(replace(w));
      dispatch(w);
    }
    return {};
  }

  const std::vector<BatchJob>& jobs_;
  const BatchOptions& options_;
  const HeadBuilder& builder_;
  std::deque<int> pending_;
  BatchSummary& summary_;
  const int to_build_;
  int finished_ = 0;
  std::vector<Worker> workers_;
  const std::chrono::steady_clock::time_point start_;
};

void writeSummaryJson(const BatchSummary& summary, const fs::path& path) {
  Json out = {{"total", summary.total},
              {"built", summary.built},
              {"skipped", summary.skipped},
              {"failed", summary.failed},
              {"front_only", summary.front_only},
              {"failed_by_code", summary.failed_by_code},
              {"quality_histogram", summary.quality_histogram},
              {"wall_seconds", summary.wall_seconds}};
  for (const auto& r : summary.results) {
    Json j = {{"id", r.id},
              {"code", std::string(errorCodeName(r.code))},
              {"seconds", r.seconds},
              {"quality", r.quality},
              {"skipped", r.skipped}};
    if (r.front_only) j["front_only"] = true;
    if (!r.message.empty()) j["message"] = r.message;
    out["heads"].push_back(j);
  }
  std::ofstream(path) << out.dump(2) << "\n";
}

}  // namespace

Expected<BatchSummary> runBatch(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                                const HeadBuilder& builder) {
  PH_RETURN_IF_ERROR(options.check());
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec)
    return makeError(ErrorCode::kIoError,
                     "cannot create " + options.out_dir.string() + ": " + ec.message());
  const auto start = std::chrono::steady_clock::now();
  BatchSummary summary;
  summary.total = int(jobs.size());
  summary.quality_histogram.assign(kHistogramBins, 0);
  summary.results.resize(jobs.size());
  BatchRun batch(jobs, options, builder, resumeFinished(jobs, options, &summary), &summary, start);

  // SIGPIPE from a dead worker must not kill the batch.
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  struct sigaction old_pipe {};
  ::sigaction(SIGPIPE, &ignore, &old_pipe);
  const Status ran = batch.run();
  batch.stop();
  ::sigaction(SIGPIPE, &old_pipe, nullptr);
  if (!ran.ok()) return ran.error();
  if (options.progress && batch.toBuild() > 0) std::cerr << "\n";
  summary.wall_seconds = batch.elapsed();
  writeSummaryJson(summary, options.out_dir / "summary.json");
  return summary;
}

std::string BatchSummary::table() const {
  std::ostringstream s;
  s << "heads      " << total << "\n"
    << "built      " << built << "\n"
    << "skipped    " << skipped << " (already built with the same inputs and options)\n"
    << "failed     " << failed << "\n";
  if (front_only > 0)
    s << "front only " << front_only << " (the profile photo could not be read: see report.json)\n";
  for (const auto& [code, n] : failed_by_code)
    s << "  " << std::left << std::setw(18) << code << n << "\n";
  s << "quality    ";
  for (size_t b = 0; b < quality_histogram.size(); ++b)
    s << std::fixed << std::setprecision(1) << b / 10.0 << "-" << (b + 1) / 10.0 << ":"
      << quality_histogram[b] << (b + 1 < quality_histogram.size() ? "  " : "\n");
  s << "wall time  " << std::fixed << std::setprecision(1) << wall_seconds << " s";
  if (wall_seconds > 0 && built > 0)
    s << " (" << std::setprecision(1) << built * 60.0 / wall_seconds << " heads/min)";
  s << "\n";
  return s.str();
}

}  // namespace ph
