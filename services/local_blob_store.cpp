// BlobStore on a local folder: a key is a relative path below the root.
#include <algorithm>
#include <fstream>
#include <sstream>

#include "services/service_store.h"

namespace ph {

namespace fs = std::filesystem;

namespace {

// Keys name files under the root; refusing anything but plain segments keeps a key from
// escaping it ("..", absolute paths, odd characters).
bool validKey(const std::string& key) {
  if (key.empty() || key.size() > 512 || key.front() == '/' || key.back() == '/') return false;
  std::stringstream ss(key);
  std::string seg;
  while (std::getline(ss, seg, '/')) {
    if (seg.empty() || seg == "." || seg == "..") return false;
    if (!std::all_of(seg.begin(), seg.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
        }))
      return false;
  }
  return true;
}

class LocalBlobStore final : public BlobStore {
 public:
  explicit LocalBlobStore(fs::path root) : root_(std::move(root)) {}

  Status put(const std::string& key, const std::string& bytes) override {
    if (!validKey(key)) return makeError(ErrorCode::kInvalidArgument, "bad blob key " + key);
    const fs::path p = root_ / key;
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    // Write then rename, so that a reader never sees half a file.
    const fs::path tmp = p.string() + ".part";
    {
      std::ofstream f(tmp, std::ios::binary);
      f.write(bytes.data(), std::streamsize(bytes.size()));
      if (!f) return makeError(ErrorCode::kIoError, "cannot write " + tmp.string());
    }
    fs::rename(tmp, p, ec);
    if (ec)
      return makeError(ErrorCode::kIoError, "cannot write " + p.string() + ": " + ec.message());
    return {};
  }

  Expected<std::string> get(const std::string& key) override {
    if (!validKey(key)) return makeError(ErrorCode::kInvalidArgument, "bad blob key " + key);
    std::ifstream f(root_ / key, std::ios::binary);
    if (!f) return makeError(ErrorCode::kNotFound, "no blob " + key);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }

  bool exists(const std::string& key) override {
    std::error_code ec;
    return validKey(key) && fs::is_regular_file(root_ / key, ec);
  }

  Status removePrefix(const std::string& prefix) override {
    if (!validKey(prefix)) return makeError(ErrorCode::kInvalidArgument, "bad blob key " + prefix);
    std::error_code ec;
    fs::remove_all(root_ / prefix, ec);
    if (ec) return makeError(ErrorCode::kIoError, "cannot remove " + prefix + ": " + ec.message());
    return {};
  }

  std::vector<std::string> list(const std::string& prefix) override {
    std::vector<std::string> out;
    if (!validKey(prefix)) return out;
    std::error_code ec;
    const fs::path dir = root_ / prefix;
    if (!fs::is_directory(dir, ec)) return out;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
         it.increment(ec))
      if (it->is_regular_file()) out.push_back(fs::relative(it->path(), root_).generic_string());
    std::sort(out.begin(), out.end());
    return out;
  }

  fs::path localPath(const std::string& key) override { return root_ / key; }

 private:
  fs::path root_;
};

}  // namespace

Expected<std::shared_ptr<BlobStore>> openLocalBlobStore(const fs::path& root) {
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec || !fs::is_directory(root))
    return makeError(ErrorCode::kIoError, "cannot create " + root.string());
  return std::shared_ptr<BlobStore>(std::make_shared<LocalBlobStore>(root));
}

}  // namespace ph
