// photohead serve --port PORT --data DIR [--workers N] [--host ADDR] [--job-timeout S]
//                 [--texture-size N] [--threads N] [--largest-face] [--no-thumbnails]
// The HTTP API (docs/openapi.json) and the web UI on embedded defaults: SQLite and a data
// folder under DIR, heads built in crash-isolated worker processes.
#include <signal.h>

#include <cstdlib>
#include <iostream>
#include <thread>

#include "api/args.h"
#include "api/pipeline_args.h"
#include "services/server.h"

#ifndef PHOTOHEAD_SOURCE_ROOT
#define PHOTOHEAD_SOURCE_ROOT "."
#endif

namespace ph::cli {
namespace {

std::filesystem::path fromEnvOr(const char* var, const std::filesystem::path& fallback) {
  const char* v = std::getenv(var);
  return v && *v ? std::filesystem::path(v) : fallback;
}

int runServe(const Args& args) {
  auto parsed = ParsedArgs::parse(args, {"--help", "--largest-face", "--no-thumbnails"});
  if (!parsed) return reportError(parsed.error());
  if (parsed->has("--help") || !parsed->get("--data")) {
    std::cerr << "usage: photohead serve --data DIR [--port PORT] [--host ADDR] [--workers N]\n"
                 "       [--job-timeout SECONDS] [--texture-size 1024|2048|4096] [--threads N]\n"
                 "       [--largest-face] [--no-thumbnails]\n"
                 "Serves the API (GET /openapi.json) and the web UI (/) on ADDR:PORT\n"
                 "(default 127.0.0.1:8080; port 0 picks a free one and prints it).\n";
    return parsed->has("--help") ? 0 : 2;
  }
  auto pipeline = pipelineOptionsFrom(*parsed);
  if (!pipeline) return reportError(pipeline.error());
  ServiceOptions o;
  o.pipeline = *pipeline;
  o.data_dir = *parsed->get("--data");
  o.host = parsed->getOr("--host", o.host);
  auto port = parsed->getInt("--port", o.port);
  if (!port) return reportError(port.error());
  auto workers = parsed->getInt("--workers", o.workers);
  if (!workers) return reportError(workers.error());
  auto timeout = parsed->getDouble("--job-timeout", o.job_timeout_s);
  if (!timeout) return reportError(timeout.error());
  o.port = *port;
  o.workers = *workers;
  o.job_timeout_s = *timeout;
  // The web UI and its npm packages live in the source tree and deploy/setup.sh's cache.
  const std::filesystem::path root = fromEnvOr("PHOTOHEAD_ROOT", PHOTOHEAD_SOURCE_ROOT);
  o.web_dir = fromEnvOr("PHOTOHEAD_WEB_DIR", root / "web");
  o.npm_dir = fromEnvOr("PHOTOHEAD_NPM_DIR", root / ".cache/npm/node_modules");
  o.openapi_file = root / "docs/openapi.json";

  // SIGINT/SIGTERM are taken by a watcher thread (started after the workers are forked).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto service = Service::create(o);
  if (!service) return reportError(service.error());
  std::cout << "photohead serve: http://" << o.host << ":" << (*service)->port() << "/ (data "
            << o.data_dir.string() << ", " << o.workers << " worker" << (o.workers == 1 ? "" : "s")
            << ")" << std::endl;
  Service* s = service->get();
  std::thread([s, stop_signals] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    std::cerr << "photohead serve: stopping (signal " << sig << ")\n";
    s->stop();
  }).detach();
  auto st = s->run();
  if (!st) return reportError(st.error());
  return 0;
}

}  // namespace
PHOTOHEAD_COMMAND("serve", "the HTTP API and the review web UI over an embedded store", runServe);
}  // namespace ph::cli
