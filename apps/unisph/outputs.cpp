#include "outputs.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <regex>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "unisph/config.hpp"
#include "unisph/io/atomic_file.hpp"
#include "unisph/util/errors.hpp"

namespace unisph::cli {

namespace fs = std::filesystem;

double monotonic_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string utc_timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, int(ms));
  return buf;
}

OutputLock& OutputLock::operator=(OutputLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

OutputLock prepare_output_dir(const fs::path& dir, bool resume) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create output directory '" + dir.string() + "': " + ec.message());
  if (!fs::is_directory(dir, ec))
    throw IoError("output path '" + dir.string() + "' exists and is not a directory");
  const fs::path lock_file = dir / ".unisph.lock";
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("cannot create '" + lock_file.string() + "': " + std::strerror(errno));
  OutputLock lock(fd);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK)
      throw IoError("output directory '" + dir.string() +
                    "' is in use by another unisph run (it holds .unisph.lock); choose another -o");
    // A file system without flock (some network mounts: ENOLCK, EOPNOTSUPP) runs unlocked, as
    // before the lock existed, rather than not at all.
    lock = OutputLock();
  }
  if (resume) return lock;  // --restart: the run goes on in its own files
  static const std::regex owned(
      R"(frames_[0-9]{6}\.vtp|frames\.(pvd|h5|xmf)|probes\.csv|summary\.json|checkpoint_[0-9]+\.h5)");
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::regex_match(name, owned)) fs::remove(it->path(), ec);
    if (ec) throw IoError("cannot remove '" + it->path().string() + "' of an earlier run: " + ec.message());
  }
  if (ec) throw IoError("cannot list output directory '" + dir.string() + "': " + ec.message());
  return lock;
}

fs::path checkpoint_path(const fs::path& dir, std::int64_t step) {
  char name[64];
  std::snprintf(name, sizeof name, "checkpoint_%06lld.h5", static_cast<long long>(step));
  return dir / name;
}

std::vector<fs::path> checkpoint_files(const fs::path& dir) {
  static const std::regex pattern(R"(checkpoint_([0-9]+)\.h5)");
  std::vector<std::pair<long long, fs::path>> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::smatch m;
    if (std::regex_match(name, m, pattern)) found.emplace_back(std::stoll(m[1].str()), it->path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> files;
  for (auto& f : found) files.push_back(std::move(f.second));
  return files;
}

// ---- RunLog ----------------------------------------------------------------------------

RunLog::RunLog(const fs::path& file, bool append, std::size_t warnings) : path_(file), warnings_(warnings) {
  file_ = std::fopen(file.c_str(), append ? "a" : "w");
  if (file_ == nullptr) throw IoError("cannot write '" + file.string() + "': " + std::strerror(errno));
}

RunLog::~RunLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void RunLog::write(LogLevel level, std::string_view message) {
  if (level == LogLevel::warning) ++warnings_;  // every warning of log.txt, the run loop's too
  if (file_ == nullptr) return;
  const std::string stamp = utc_timestamp();
  const int n = std::fprintf(file_, "%s %s: %.*s\n", stamp.c_str(), to_string(level), int(message.size()),
                             message.data());
  if (n < 0 || std::fflush(file_) != 0) failed_ = true;
}

LogSink RunLog::sink() {
  return [this](LogLevel level, std::string_view message) { write(level, message); };
}

// ---- CsvFile ---------------------------------------------------------------------------

CsvFile::CsvFile(const fs::path& file, const std::vector<std::string>& header, double flush_seconds,
                 std::optional<std::size_t> resume_rows)
    : path_(file), flush_seconds_(flush_seconds) {
  std::string head;
  for (const auto& h : header) head += (head.empty() ? "" : ",") + h;
  head += '\n';
  if (resume_rows) {
    // --restart: keep the header and the first resume_rows rows, drop what the interrupted run
    // wrote after its checkpoint, and append from there.
    const std::string text = io::read_file(file);
    if (text.compare(0, head.size(), head) != 0)
      throw IoError("cannot resume '" + file.string() + "': its header is not this run's");
    std::size_t at = head.size();
    for (std::size_t r = 0; r < *resume_rows; ++r) {
      const std::size_t nl = text.find('\n', at);
      if (nl == std::string::npos)
        throw IoError("cannot resume '" + file.string() + "': it has " + std::to_string(r) + " whole rows, the checkpoint " +
                      std::to_string(*resume_rows));
      at = nl + 1;
    }
    std::error_code ec;
    fs::resize_file(file, at, ec);
    if (ec) throw IoError("cannot resume '" + file.string() + "': " + ec.message());
    rows_ = *resume_rows;
  }
  file_ = std::fopen(file.c_str(), resume_rows ? "a" : "w");
  if (file_ == nullptr) throw IoError("cannot write '" + file.string() + "': " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IONBF, 0);  // one write(2) per flush(), of whole rows
  if (resume_rows) return;
  pending_ = head;
  flush();
}

CsvFile::~CsvFile() {
  if (file_ == nullptr) return;
  try {
    flush();
  } catch (const IoError&) {  // best effort: a destructor does not throw
  }
  std::fclose(file_);
}

void CsvFile::check(bool ok, const char* what) {
  if (!ok) throw IoError("cannot " + std::string(what) + " '" + path_.string() + "': " + std::strerror(errno));
}

void CsvFile::row(const std::vector<double>& values) {
  std::string line;
  char buf[40];
  for (std::size_t k = 0; k < values.size(); ++k) {
    const double v = values[k];
    if (std::isnan(v)) std::snprintf(buf, sizeof buf, "nan");
    else if (v == std::trunc(v) && std::abs(v) < 1e15) std::snprintf(buf, sizeof buf, "%.0f", v);
    else std::snprintf(buf, sizeof buf, "%.10g", v);
    if (k) line += ',';
    line += buf;
  }
  line += '\n';
  pending_ += line;
  ++rows_;
  const double now = monotonic_seconds();
  if (now - last_flush_ >= flush_seconds_) flush();
}

void CsvFile::flush() {
  errno = 0;
  if (!pending_.empty()) {
    check(std::fwrite(pending_.data(), 1, pending_.size(), file_) == pending_.size() && !std::ferror(file_), "write");
    pending_.clear();
  }
  last_flush_ = monotonic_seconds();
}

// ---- summary.json ----------------------------------------------------------------------

std::string summary_json(const RunReport& r) {
  using Json = nlohmann::ordered_json;  // keys in the order written
  const RunSummary& s = r.summary;
  Json solves = Json::array();
  for (std::size_t k = 0; k < s.solves.size(); ++k) {
    const auto& v = s.solves[k];
    solves.push_back({{"name", v.name},
                      {"mean_iterations", v.mean_iterations},
                      {"max_iterations", v.max_iterations},
                      {"total_iterations", v.total_iterations},
                      {"not_converged", v.not_converged},
                      {"time_s", k < s.time.solve.size() ? s.time.solve[k] : 0.0}});
  }
  Json phases = {{"neighbors", s.time.neighbors}, {"density", s.time.density}, {"non_pressure", s.time.non_pressure}};
  for (std::size_t k = 0; k < s.solves.size() && k < s.time.solve.size(); ++k)
    phases["solve_" + s.solves[k].name] = s.time.solve[k];
  phases["integrate"] = s.time.integrate;
  phases["output"] = r.output_time_s;
  const Json j = {{"unisph_version", UNISPH_VERSION_STRING},
                  {"status", r.status},
                  {"message", r.message},
                  {"case", r.case_file},
                  {"output_dir", r.output_dir},
                  {"description", r.description},
                  {"dimension", r.dimension},
                  {"scalar", r.scalar},
                  {"kernel", r.kernel},
                  {"method", r.method},
                  {"threads", r.threads},
                  {"particles", {{"fluid", s.fluid_particles}, {"boundary", s.boundary_particles}}},
                  {"steps", s.steps},
                  {"sim_time", s.sim_time},
                  {"end_time", r.end_time},
                  {"mean_dt", s.mean_dt},
                  {"wall_time_s", r.wall_time_s},
                  {"solver_wall_time_s", s.wall_time},
                  {"frames", r.frames},
                  {"warnings", r.warnings},
                  {"solves", std::move(solves)},
                  {"mean_density_error", s.mean_density_error},
                  {"max_density_error", s.max_density_error},
                  {"max_outside_domain", s.max_outside_domain},
                  {"max_outside_depth_m", s.max_outside_depth},
                  {"rejected_steps", s.rejected_steps},
                  {"dt_min_steps", s.dt_min_steps},
                  {"phase_times_s", std::move(phases)},
                  {"particle_steps_per_second", s.particle_steps_per_second},
                  {"memory_bytes", r.memory_bytes}};
  // Non-finite numbers become null; bytes that are not UTF-8 (a path) become U+FFFD.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace unisph::cli
