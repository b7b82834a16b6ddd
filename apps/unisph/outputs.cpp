#include "outputs.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <regex>
#include <sstream>

#include "unisph/config.hpp"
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

void prepare_output_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create output directory '" + dir.string() + "': " + ec.message());
  if (!fs::is_directory(dir, ec))
    throw IoError("output path '" + dir.string() + "' exists and is not a directory");
  static const std::regex owned(R"(frames_[0-9]{6}\.vtp|frames\.(pvd|h5|xmf)|probes\.csv|summary\.json)");
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::regex_match(name, owned)) fs::remove(it->path(), ec);
    if (ec) throw IoError("cannot remove '" + it->path().string() + "' of an earlier run: " + ec.message());
  }
  if (ec) throw IoError("cannot list output directory '" + dir.string() + "': " + ec.message());
}

// ---- RunLog ----------------------------------------------------------------------------

RunLog::RunLog(const fs::path& file) : path_(file) {
  file_ = std::fopen(file.c_str(), "w");
  if (file_ == nullptr) throw IoError("cannot write '" + file.string() + "': " + std::strerror(errno));
}

RunLog::~RunLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void RunLog::write(LogLevel level, std::string_view message) {
  if (file_ == nullptr) return;
  const std::string stamp = utc_timestamp();
  const int n = std::fprintf(file_, "%s %s: %.*s\n", stamp.c_str(), to_string(level), int(message.size()),
                             message.data());
  if (n < 0 || std::fflush(file_) != 0) failed_ = true;
}

LogSink RunLog::sink() {
  return [this](LogLevel level, std::string_view message) {
    if (level == LogLevel::warning) ++warnings_;
    write(level, message);
  };
}

// ---- CsvFile ---------------------------------------------------------------------------

CsvFile::CsvFile(const fs::path& file, const std::vector<std::string>& header, double flush_seconds)
    : path_(file), columns_(header.size()), flush_seconds_(flush_seconds) {
  file_ = std::fopen(file.c_str(), "w");
  if (file_ == nullptr) throw IoError("cannot write '" + file.string() + "': " + std::strerror(errno));
  std::string line;
  for (const auto& h : header) line += (line.empty() ? "" : ",") + h;
  line += '\n';
  check(std::fputs(line.c_str(), file_) >= 0, "write");
  flush();
}

CsvFile::~CsvFile() {
  if (file_ != nullptr) std::fclose(file_);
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
  errno = 0;
  check(std::fputs(line.c_str(), file_) >= 0, "write");
  ++rows_;
  const double now = monotonic_seconds();
  if (now - last_flush_ >= flush_seconds_) flush();
}

void CsvFile::flush() {
  errno = 0;
  check(std::fflush(file_) == 0 && !std::ferror(file_), "write");
  last_flush_ = monotonic_seconds();
}

// ---- summary.json ----------------------------------------------------------------------

namespace {

class Json {
 public:
  Json& key(std::string_view k) {
    separate();
    string(k);
    os_ << ": ";
    after_key_ = true;
    return *this;
  }
  Json& open(char c) {
    start_item();
    os_ << c;
    first_.push_back(true);
    return *this;
  }
  Json& close(char c) {
    first_.pop_back();
    os_ << '\n';
    indent();
    os_ << c;
    return *this;
  }
  Json& value(double v) {
    start_item();
    if (!std::isfinite(v)) os_ << "null";
    else if (v == std::trunc(v) && std::abs(v) < 1e15) os_ << static_cast<long long>(v);
    else {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      os_ << buf;
    }
    return *this;
  }
  Json& value(std::string_view s) {
    start_item();
    string(s);
    return *this;
  }
  Json& value(const std::string& s) { return value(std::string_view(s)); }
  Json& value(const char* s) { return value(std::string_view(s)); }
  std::string str() const { return os_.str() + "\n"; }

 private:
  /// A value right after its key goes on the key's line; an array element or the top level
  /// starts a new line.
  void start_item() {
    if (after_key_) after_key_ = false;
    else if (!first_.empty()) separate();
  }
  void separate() {
    if (!first_.back()) os_ << ',';
    first_.back() = false;
    os_ << '\n';
    indent();
  }
  void indent() {
    for (std::size_t i = 0; i < first_.size(); ++i) os_ << "  ";
  }
  void string(std::string_view s) {
    os_ << '"';
    for (char c : s) {
      switch (c) {
        case '"': os_ << "\\\""; break;
        case '\\': os_ << "\\\\"; break;
        case '\n': os_ << "\\n"; break;
        case '\t': os_ << "\\t"; break;
        case '\r': os_ << "\\r"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            os_ << buf;
          } else {
            os_ << c;
          }
      }
    }
    os_ << '"';
  }
  std::ostringstream os_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

}  // namespace

std::string summary_json(const RunReport& r) {
  const RunSummary& s = r.summary;
  Json j;
  j.open('{');
  j.key("unisph_version").value(UNISPH_VERSION_STRING);
  j.key("status").value(r.status);
  j.key("message").value(r.message);
  j.key("case").value(r.case_file);
  j.key("output_dir").value(r.output_dir);
  j.key("description").value(r.description);
  j.key("dimension").value(double(r.dimension));
  j.key("scalar").value(r.scalar);
  j.key("kernel").value(r.kernel);
  j.key("method").value(r.method);
  j.key("threads").value(double(r.threads));
  j.key("particles").open('{');
  j.key("fluid").value(double(s.fluid_particles));
  j.key("boundary").value(double(s.boundary_particles));
  j.close('}');
  j.key("steps").value(double(s.steps));
  j.key("sim_time").value(s.sim_time);
  j.key("end_time").value(r.end_time);
  j.key("mean_dt").value(s.mean_dt);
  j.key("wall_time_s").value(r.wall_time_s);
  j.key("solver_wall_time_s").value(s.wall_time);
  j.key("frames").value(double(r.frames));
  j.key("warnings").value(double(r.warnings));
  j.key("solves").open('[');
  for (std::size_t k = 0; k < s.solves.size(); ++k) {
    const auto& v = s.solves[k];
    j.open('{');
    j.key("name").value(v.name);
    j.key("mean_iterations").value(v.mean_iterations);
    j.key("max_iterations").value(double(v.max_iterations));
    j.key("total_iterations").value(double(v.total_iterations));
    j.key("not_converged").value(double(v.not_converged));
    j.key("time_s").value(k < s.time.solve.size() ? s.time.solve[k] : 0.0);
    j.close('}');
  }
  j.close(']');
  j.key("mean_density_error").value(s.mean_density_error);
  j.key("max_density_error").value(s.max_density_error);
  j.key("max_outside_domain").value(s.max_outside_domain);
  j.key("max_outside_depth_m").value(s.max_outside_depth);
  j.key("phase_times_s").open('{');
  j.key("neighbors").value(s.time.neighbors);
  j.key("density").value(s.time.density);
  j.key("non_pressure").value(s.time.non_pressure);
  for (std::size_t k = 0; k < s.solves.size() && k < s.time.solve.size(); ++k)
    j.key("solve_" + s.solves[k].name).value(s.time.solve[k]);
  j.key("integrate").value(s.time.integrate);
  j.key("output").value(r.output_time_s);
  j.close('}');
  j.key("particle_steps_per_second").value(s.particle_steps_per_second);
  j.key("memory_bytes").value(double(r.memory_bytes));
  j.close('}');
  return j.str();
}

}  // namespace unisph::cli
