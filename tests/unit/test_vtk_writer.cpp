// VtkSeriesWriter: frames are read back by a minimal .vtp reader below (appended raw data,
// optional zlib blocks) and compared bit for bit with what was written.
#include <sys/resource.h>
#include <unistd.h>
#include <zlib.h>

#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "check.hpp"
#include "unisph/io/atomic_file.hpp"
#include "unisph/io/vtk_writer.hpp"

namespace fs = std::filesystem;
using namespace unisph;
using namespace unisph::io;

namespace {

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() /
           ("unisph_test_vtk_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Value of attribute `key` in an XML tag, or "" if absent.
std::string attribute(const std::string& tag, const std::string& key) {
  const std::string needle = " " + key + "=\"";
  const auto at = tag.find(needle);
  if (at == std::string::npos) return "";
  const auto begin = at + needle.size();
  return tag.substr(begin, tag.find('"', begin) - begin);
}

struct Array {
  std::string type;
  int components = 0;
  std::string bytes;  // decoded
};

/// A minimal reader of our .vtp files: every appended DataArray by Name, decoded.
std::map<std::string, Array> read_vtp(const fs::path& p, std::string* header_out = nullptr) {
  const std::string text = read_all(p);
  const auto appended = text.find("<AppendedData encoding=\"raw\">");
  CHECK(appended != std::string::npos);
  const auto base = text.find('_', appended) + 1;
  const std::string header = text.substr(0, appended);
  if (header_out) *header_out = header;
  const bool compressed = header.find("compressor=\"vtkZLibDataCompressor\"") != std::string::npos;
  CHECK(header.find("header_type=\"UInt64\"") != std::string::npos);
  std::map<std::string, Array> out;
  for (auto at = header.find("<DataArray"); at != std::string::npos;
       at = header.find("<DataArray", at + 1)) {
    const std::string tag = header.substr(at, header.find('>', at) - at);
    if (attribute(tag, "format") != "appended") continue;
    Array a;
    a.type = attribute(tag, "type");
    a.components = std::stoi(attribute(tag, "NumberOfComponents"));
    std::size_t pos = base + std::stoull(attribute(tag, "offset"));
    auto word = [&](std::size_t i) {
      std::uint64_t w;
      std::memcpy(&w, text.data() + pos + 8 * i, 8);
      return w;
    };
    if (!compressed) {
      a.bytes = text.substr(pos + 8, word(0));
    } else {
      const std::uint64_t blocks = word(0), block_size = word(1), last = word(2);
      std::size_t data = pos + 8 * (3 + blocks);
      for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::uint64_t csize = word(3 + b);
        const uLongf expected = (b + 1 == blocks && last != 0) ? last : block_size;
        uLongf size = expected + 1;  // room for one byte more: a wrong header is detected
        std::string block(size, '\0');
        const int rc = uncompress(reinterpret_cast<Bytef*>(block.data()), &size,
                                  reinterpret_cast<const Bytef*>(text.data() + data), csize);
        CHECK(rc == Z_OK);
        CHECK_MSG(size == expected, "block " << b << " inflates to " << size
                                             << " bytes, header says " << expected);
        a.bytes += block.substr(0, size);
        data += csize;
      }
    }
    out[attribute(tag, "Name")] = a;
  }
  return out;
}

template <class T>
std::string bytes_of(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

template <class T>
std::vector<T> values_of(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

/// Values with full mantissas, different per frame, so a bit-exact comparison means something.
std::vector<double> wiggle(std::size_t count, int frame) {
  std::vector<double> v(count);
  for (std::size_t i = 0; i < count; ++i) v[i] = std::sin(0.37 * double(i) + frame) * 1234.5678;
  return v;
}

/// 2-component tuples as the writer must store them: 3 components, z = 0.
template <class T>
std::vector<T> padded(const std::vector<T>& xy) {
  std::vector<T> out;
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2)
    out.insert(out.end(), {xy[i], xy[i + 1], T(0)});
  return out;
}

struct Pvd {
  std::vector<double> times;
  std::vector<std::string> files;
};

Pvd read_pvd(const fs::path& p) {
  const std::string text = read_all(p);
  CHECK(text.find("<VTKFile type=\"Collection\"") != std::string::npos);
  CHECK(text.find("</VTKFile>") != std::string::npos);
  Pvd pvd;
  for (auto at = text.find("<DataSet"); at != std::string::npos;
       at = text.find("<DataSet", at + 1)) {
    const std::string tag = text.substr(at, text.find('>', at) - at);
    pvd.times.push_back(std::stod(attribute(tag, "timestep")));
    pvd.files.push_back(attribute(tag, "file"));
  }
  return pvd;
}

bool has_temp_files(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) return true;
  return false;
}

/// Writes three 3D double frames and checks every array, the cells, the time and the .pvd.
void check_3d_series(bool compress) {
  TempDir dir(compress ? "3dz" : "3d");
  VtkSeriesWriter writer(dir.path, "run", {.compress = compress});
  CHECK(fs::exists(writer.pvd_path()));
  CHECK(read_pvd(writer.pvd_path()).times.empty());
  const std::size_t n = compress ? 20000 : 7;  // compressed: several zlib blocks
  const std::vector<double> times{0.0, 0.1, 0.1 + 0.2};
  for (int f = 0; f < 3; ++f) {
    const auto x = wiggle(3 * n, f), v = wiggle(3 * n, f + 10), p = wiggle(n, f + 20);
    std::vector<float> rho(n);
    std::vector<std::int64_t> id(n);
    std::vector<std::int32_t> flag(n);
    for (std::size_t i = 0; i < n; ++i) {
      rho[i] = static_cast<float>(1000.0 + p[i] / 3.0);
      id[i] = (std::int64_t{1} << 40) + std::int64_t(i) * (f + 1);
      flag[i] = -std::int32_t(i) - f;
    }
    FrameData frame;
    frame.time = times[f];
    frame.set_points(std::span<const double>(x), 3);
    frame.add_vector("velocity", std::span<const double>(v), 3);
    frame.add_scalar("density", std::span<const float>(rho));
    frame.add_scalar("pressure", std::span<const double>(p));
    frame.add_scalar("id", std::span<const std::int64_t>(id));
    frame.add_scalar("flag", std::span<const std::int32_t>(flag));
    const fs::path written = writer.write(frame);
    CHECK(written == writer.frame_path(f));
    CHECK(writer.frame_count() == std::size_t(f + 1));

    std::string header;
    auto arrays = read_vtp(written, &header);
    CHECK(attribute(header.substr(header.find("<Piece")), "NumberOfPoints") == std::to_string(n));
    CHECK(attribute(header.substr(header.find("<Piece")), "NumberOfVerts") == std::to_string(n));
    CHECK(arrays["Points"].type == "Float64" && arrays["Points"].components == 3);
    CHECK(arrays["Points"].bytes == bytes_of(x));
    CHECK(arrays["velocity"].type == "Float64" && arrays["velocity"].components == 3);
    CHECK(arrays["velocity"].bytes == bytes_of(v));
    CHECK(arrays["density"].type == "Float32" && arrays["density"].components == 1);
    CHECK(arrays["density"].bytes == bytes_of(rho));
    CHECK(arrays["pressure"].bytes == bytes_of(p));
    CHECK(arrays["id"].type == "Int64" && arrays["id"].bytes == bytes_of(id));
    CHECK(arrays["flag"].type == "Int32" && arrays["flag"].bytes == bytes_of(flag));
    std::vector<std::int32_t> connectivity(n), offsets(n);
    for (std::size_t i = 0; i < n; ++i)
      connectivity[i] = std::int32_t(i), offsets[i] = std::int32_t(i + 1);
    CHECK(arrays["connectivity"].type == "Int32");
    CHECK(arrays["connectivity"].bytes == bytes_of(connectivity));
    CHECK(arrays["offsets"].bytes == bytes_of(offsets));
    const auto tv = header.find("Name=\"TimeValue\"");
    CHECK(tv != std::string::npos);
    CHECK(std::stod(header.substr(header.find('>', tv) + 1)) == times[f]);

    const Pvd pvd = read_pvd(writer.pvd_path());
    CHECK(pvd.times.size() == std::size_t(f + 1));
    for (int g = 0; g <= f && g < int(pvd.times.size()); ++g) {
      CHECK(pvd.times[g] == times[g]);  // shortest round-trip text: exact
      CHECK(pvd.files[g] == writer.frame_path(g).filename().string());
      CHECK(fs::exists(dir.path / pvd.files[g]));
    }
  }
  CHECK(!has_temp_files(dir.path));
}

}  // namespace

TEST_CASE("vtk: 3D double frames round-trip bit-exactly and the pvd lists them") {
  check_3d_series(false);
}

TEST_CASE("vtk: compressed frames decompress to the written data") { check_3d_series(true); }

TEST_CASE("vtk: 2D float positions and vectors are padded with z = 0") {
  for (bool compress : {false, true}) {
    TempDir dir(compress ? "2dz" : "2d");
    VtkSeriesWriter writer(dir.path, "flat", {.compress = compress});
    // 8192 floats x 3 = 96 KiB: with 64 KiB zlib blocks, one full and one partial block;
    // the int64 ids are exactly 64 KiB, a single full block.
    const std::size_t n = 8192;
    for (int f = 0; f < 2; ++f) {
      const auto xd = wiggle(2 * n, f), vd = wiggle(2 * n, f + 5);
      std::vector<float> x(xd.begin(), xd.end()), v(vd.begin(), vd.end());
      std::vector<std::int64_t> id(n);
      for (std::size_t i = 0; i < n; ++i) id[i] = std::int64_t(n - i);
      FrameData frame;
      frame.time = 0.25 * f;
      frame.set_points(std::span<const float>(x), 2);
      frame.add_vector("velocity", std::span<const float>(v), 2);
      frame.add_scalar("id", std::span<const std::int64_t>(id));
      auto arrays = read_vtp(writer.write(frame));
      CHECK(arrays["Points"].type == "Float32" && arrays["Points"].components == 3);
      CHECK(arrays["Points"].bytes == bytes_of(padded(x)));
      CHECK(arrays["velocity"].components == 3);
      CHECK(arrays["velocity"].bytes == bytes_of(padded(v)));
      CHECK(arrays["id"].bytes == bytes_of(id));
      CHECK(values_of<std::int32_t>(arrays["offsets"].bytes).back() == std::int32_t(n));
    }
    CHECK(read_pvd(writer.pvd_path()).times.size() == 2);
    CHECK(!has_temp_files(dir.path));
  }
}

TEST_CASE("vtk: times are the shortest text that reads back, names are XML-escaped") {
  TempDir dir("text");
  VtkSeriesWriter writer(dir.path, "r&d<'1'>");
  const std::vector<double> x{0, 0, 0};
  for (const double t : {8.35, 0.1 + 0.2}) {
    FrameData frame;
    frame.time = t;
    frame.set_points(std::span<const double>(x), 3);
    std::string header;
    read_vtp(writer.write(frame), &header);
    const std::string text = t == 8.35 ? "8.35" : "0.30000000000000004";  // not 8.3499999999999996
    CHECK_MSG(header.find("format=\"ascii\">" + text + "</DataArray>") != std::string::npos, header);
  }
  const std::string pvd = read_all(writer.pvd_path());
  CHECK_MSG(pvd.find("timestep=\"8.35\" group=\"\" part=\"0\" file=\"r&amp;d&lt;&apos;1&apos;&gt;_000000.vtp\"") !=
                std::string::npos,
            pvd);
  CHECK_MSG(pvd.find("timestep=\"0.30000000000000004\"") != std::string::npos, pvd);
  const Pvd list = read_pvd(writer.pvd_path());
  CHECK(list.files.size() == 2 && list.files[1] == "r&amp;d&lt;&apos;1&apos;&gt;_000001.vtp");
  CHECK(fs::exists(dir.path / "r&d<'1'>_000001.vtp"));
}

TEST_CASE("vtk: an empty frame is a valid file") {
  TempDir dir("empty");
  VtkSeriesWriter writer(dir.path, "none");
  FrameData frame;
  frame.time = 1.5;
  frame.set_points(std::span<const double>(), 3);
  frame.add_scalar("density", std::span<const double>());
  auto arrays = read_vtp(writer.write(frame));
  CHECK(arrays["Points"].bytes.empty());
  CHECK(arrays.count("density") == 1);
}

TEST_CASE("vtk: an unwritable or missing directory throws IoError at construction") {
  TempDir dir("bad");
  const fs::path file = dir.path / "plain_file";
  std::ofstream(file) << "x";
  CHECK_THROWS(VtkSeriesWriter(file / "sub", "run"), IoError);   // below a regular file
  CHECK_THROWS(VtkSeriesWriter(file, "run"), IoError);           // a file, not a directory
  CHECK_THROWS(VtkSeriesWriter(dir.path / "missing", "run"), IoError);
  CHECK_THROWS(VtkSeriesWriter("/proc", "run"), IoError);        // not writable even by root
  CHECK_THROWS(VtkSeriesWriter(dir.path, "a/b"), ConfigError);
  try {
    VtkSeriesWriter writer(dir.path / "missing", "run");
  } catch (const IoError& e) {
    CHECK_MSG(std::string(e.what()).find("missing") != std::string::npos, e.what());
  }
  try {
    VtkSeriesWriter writer("/proc", "run");
  } catch (const IoError& e) {
    CHECK_MSG(std::string(e.what()).find("/proc/run.pvd") != std::string::npos, e.what());
  }
  CHECK(!has_temp_files(dir.path));
}

TEST_CASE("vtk: a failed write (file size limit) keeps earlier frames and the pvd intact") {
  TempDir dir("full");
  VtkSeriesWriter writer(dir.path, "run");
  const auto x = wiggle(3 * 10, 0);
  FrameData small;
  small.set_points(std::span<const double>(x), 3);
  const fs::path first = writer.write(small);
  const std::string first_bytes = read_all(first), pvd_bytes = read_all(writer.pvd_path());

  const auto big_x = wiggle(3 * 100000, 1);
  FrameData big;
  big.time = 1.0;
  big.set_points(std::span<const double>(big_x), 3);
  // RLIMIT_FSIZE makes write() fail with EFBIG, like a full disk; SIGXFSZ must be ignored.
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit limited = old;
  limited.rlim_cur = 64 * 1024;
  setrlimit(RLIMIT_FSIZE, &limited);
  bool thrown = false;
  try {
    writer.write(big);
  } catch (const IoError& e) {
    thrown = true;
    CHECK_MSG(std::string(e.what()).find("run_000001.vtp") != std::string::npos, e.what());
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  CHECK(thrown);
  CHECK(writer.frame_count() == 1);
  CHECK(read_all(first) == first_bytes);
  CHECK(read_all(writer.pvd_path()) == pvd_bytes);
  CHECK(!fs::exists(writer.frame_path(1)));
  CHECK(!has_temp_files(dir.path));
  // The writer is still usable and reuses the index.
  CHECK(writer.write(big) == writer.frame_path(1));
  CHECK(read_pvd(writer.pvd_path()).times.size() == 2);
}

TEST_CASE("vtk: a failed .pvd update rolls the frame back") {
  TempDir dir("pvd");
  VtkSeriesWriter writer(dir.path, "run");
  const auto x = wiggle(3 * 10, 0);
  FrameData frame;
  frame.set_points(std::span<const double>(x), 3);
  // A directory in place of the .pvd: the frame itself is written, the rename of the .pvd fails.
  fs::remove(writer.pvd_path());
  fs::create_directories(writer.pvd_path() / "blocker");
  CHECK_THROWS(writer.write(frame), IoError);
  CHECK(writer.frame_count() == 0);
  CHECK(!fs::exists(writer.frame_path(0)));
  CHECK(!has_temp_files(dir.path));
  fs::remove_all(writer.pvd_path());
  CHECK(writer.write(frame) == writer.frame_path(0));
  CHECK(read_pvd(writer.pvd_path()).files.size() == 1);
}

TEST_CASE("vtk: invalid frames throw IoError and write nothing") {
  TempDir dir("invalid");
  VtkSeriesWriter writer(dir.path, "run");
  const std::vector<double> x(12, 1.0), wrong(5, 2.0);
  FrameData frame;
  CHECK_THROWS(frame.set_points(std::span<const double>(x), 4), IoError);
  frame.set_points(std::span<const double>(x), 3);
  CHECK(frame.n == 4);
  CHECK_THROWS(frame.add_scalar("p", std::span<const double>(wrong)), IoError);
  CHECK_THROWS(frame.add_scalar("bad name", std::span<const double>(x.data(), 4)), IoError);
  CHECK_THROWS(frame.add_scalar("", std::span<const double>(x.data(), 4)), IoError);
  frame.add_scalar("p", std::span<const double>(x.data(), 4));
  frame.add_scalar("p", std::span<const double>(x.data(), 4));
  CHECK_THROWS(writer.write(frame), IoError);  // duplicate name
  frame.arrays.pop_back();
  frame.time = std::nan("");
  CHECK_THROWS(writer.write(frame), IoError);
  CHECK(writer.frame_count() == 0);
  CHECK(!fs::exists(writer.frame_path(0)));
}

TEST_CASE("atomic file: an uncommitted file leaves the target untouched") {
  TempDir dir("atomic");
  const fs::path target = dir.path / "data.txt";
  write_file_atomic(target, "old");
  {
    AtomicFile file(target);
    file.write("new content");
    CHECK(fs::exists(file.temp_path()));
    CHECK(read_all(target) == "old");
  }  // no commit
  CHECK(read_all(target) == "old");
  CHECK(!has_temp_files(dir.path));
  write_file_atomic(target, "new");
  CHECK(read_all(target) == "new");
  CHECK_THROWS(write_file_atomic(dir.path / "no" / "such", "x"), IoError);
}
