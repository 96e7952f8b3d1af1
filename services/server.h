#pragma once
// `photohead serve`: the HTTP API (docs/openapi.json) and the web UI over a HeadStore, a
// JobQueue and a BlobStore (services/service_store.h), with heads built in crash-isolated
// worker processes (services/worker_pool.h). httplib stays inside server.cpp.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "services/batch.h"
#include "services/pipeline.h"

namespace ph {

struct ServiceOptions {
  std::string host = "127.0.0.1";  // loopback unless told otherwise
  int port = 8080;                 // 0 picks a free port (see Service::port())
  std::filesystem::path data_dir;  // store.db, blobs/ (photos and results); required
  int workers = 1;                 // worker processes building heads, 1..64
  double job_timeout_s = 900.0;    // per job; an overrun fails the head with JOB_TIMEOUT
  // A whole request body; larger ones get 413 UPLOAD_TOO_LARGE before any byte is parsed.
  // Two 12-MP JPEGs are ~10 MB; a batch of many pairs needs more (sized for 30 pairs).
  int64_t max_upload_bytes = 256ll << 20;
  int64_t max_photo_bytes = 40ll << 20;  // one photo of an upload
  // Photo pixel count, read from the image header before any decoding (IMAGE_TOO_LARGE).
  int64_t max_pixels = 120'000'000;
  int min_photo_dimension = 64;  // smaller photos get IMAGE_TOO_SMALL
  int max_batch_pairs = 1000;
  int http_threads = 64;  // one per open keep-alive connection; more wait
  // Connections the kernel holds for accept(); Linux caps it at net.core.somaxconn (4096).
  int listen_backlog = 1024;
  // Web UI and its npm dependencies (served at /vendor/three/); empty disables them.
  std::filesystem::path web_dir;
  std::filesystem::path npm_dir;       // node_modules folder
  std::filesystem::path openapi_file;  // served at /openapi.json
  PipelineOptions pipeline;            // used when no builder is given to Service::create

  Status check() const;
};

class Service {
 public:
  // Opens (or creates and migrates) the store in data_dir, loads the pipeline unless a
  // `builder` is given (tests inject one that crashes or stalls), starts the worker pool and
  // binds the port. Call before the process starts other threads. Errors: INVALID_ARGUMENT,
  // IO_ERROR (store, data folder or port), ASSET_MISSING/ASSET_CORRUPT (pipeline).
  static Expected<std::unique_ptr<Service>> create(const ServiceOptions& options,
                                                   HeadBuilder builder = {});
  ~Service();  // stops serving and the workers

  int port() const;
  // Serves until stop(); returns when stopped.
  Status run();
  // Thread-safe, also from a signal-watching thread.
  void stop();
  // Serves in a background thread (tests); stop() or the destructor ends it.
  void runInBackground();

  // Opaque here; services/internal/server_impl.h defines it for the service's .cpp files.
  struct Impl;

 private:
  Service();
  std::unique_ptr<Impl> impl_;
};

}  // namespace ph
