#include "unisph/io/hdf5_writer.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "format.hpp"
#include "unisph/io/atomic_file.hpp"
#include "unisph/util/errors.hpp"

namespace unisph::io {

namespace {

// Target chunk size in bytes: large enough for gzip and fast bulk writes, small enough that a
// reader of a few points does not decompress a whole frame.
constexpr std::size_t chunk_bytes = std::size_t{1} << 20;

/// k zero-padded to `width` digits: the names of frame groups (6) and checkpoint fields (3).
std::string numbered(std::size_t k, int width) {
  char digits[32];
  std::snprintf(digits, sizeof digits, "%0*zu", width, k);
  return digits;
}

/// HDF5's description of the last failure: the outermost and innermost messages of the stack.
std::string hdf5_error() {
  struct Messages {
    std::string outer, inner;
  } messages;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto* m = static_cast<Messages*>(data);
        const std::string desc = (e && e->desc) ? e->desc : "";
        if (m->outer.empty()) m->outer = desc;
        m->inner = desc;
        return 0;
      },
      &messages);
  H5Eclear2(H5E_DEFAULT);
  if (messages.outer.empty()) return "unknown HDF5 error";
  // The file driver's message is a long "time = ..., errno = 27, error message = '...', buf
  // = ..." line; the OS error text is what a user can act on.
  const std::string key = "error message = '";
  if (const auto at = messages.inner.find(key); at != std::string::npos) {
    const auto begin = at + key.size();
    messages.inner = messages.inner.substr(begin, messages.inner.find('\'', begin) - begin);
  }
  if (messages.inner == messages.outer) return messages.outer;
  return messages.outer + ": " + messages.inner;
}

/// An open HDF5 identifier, closed with the matching H5?close in the destructor.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close, const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw IoError(what + ": " + hdf5_error());
  }
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, -1);
      close_ = other.close_;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  hid_t release() noexcept { return std::exchange(id_, -1); }
  void reset() noexcept {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

/// Before the first HDF5 call of each entry point: no atexit clean-up by HDF5, and errors
/// become IoError, never stderr text. HDF5 1.10's clean-up at exit closes the files still in
/// its ID table, and one whose close failed (a full disk) crashed it there: SIGSEGV in
/// H5F__close_cb after the run had reported its I/O error (issue 17, item 15). Each writer
/// closes its own files; what a failed close leaves open is the kernel's to release.
void init_hdf5() {
  static const bool once = [] {
    H5dont_atexit();
    return true;
  }();
  (void)once;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw IoError(what + ": " + hdf5_error());
}

hid_t native_type(ScalarType type) {
  switch (type) {
    case ScalarType::float32: return H5T_NATIVE_FLOAT;
    case ScalarType::float64: return H5T_NATIVE_DOUBLE;
    case ScalarType::int32: return H5T_NATIVE_INT32;
    case ScalarType::int64: return H5T_NATIVE_INT64;
  }
  return H5T_NATIVE_DOUBLE;
}

const char* xdmf_number_type(ScalarType type) {
  return (type == ScalarType::float32 || type == ScalarType::float64) ? "Float" : "Int";
}

/// Writes dataset `name` in `group`: n values (components == 1) or n x 3 (2 is padded to 3).
void write_dataset(hid_t group, const std::string& name, ScalarType type, int components,
                   const void* data, std::size_t n, const Hdf5WriterOptions& options,
                   const std::string& where) {
  std::vector<unsigned char> padded;
  if (components == 2) {
    padded = detail::pad_to_3(data, n, size_of(type));
    data = padded.data();
    components = 3;
  }
  const int rank = components == 1 ? 1 : 2;
  const hsize_t dims[2] = {static_cast<hsize_t>(n), static_cast<hsize_t>(components)};
  const std::string what = "cannot write dataset '" + where + "/" + name + "'";
  Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose, what);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, what);
  if (n > 0) {  // an empty dataset cannot be chunked with fixed dimensions
    const std::size_t row_bytes = size_of(type) * static_cast<std::size_t>(components);
    const hsize_t rows = std::clamp<hsize_t>(chunk_bytes / row_bytes, 1, n);
    const hsize_t chunk[2] = {rows, static_cast<hsize_t>(components)};
    check(H5Pset_chunk(dcpl.get(), rank, chunk), what);
    if (options.compress) {
      check(H5Pset_shuffle(dcpl.get()), what);
      check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(options.gzip_level)), what);
    }
  }
  const hid_t h5type = native_type(type);
  Handle dset(H5Dcreate2(group, name.c_str(), h5type, space.get(), H5P_DEFAULT, dcpl.get(),
                         H5P_DEFAULT),
              H5Dclose, what);
  if (n > 0) check(H5Dwrite(dset.get(), h5type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
}

struct XmfArray {
  std::string name;
  ScalarType type;
  int components;  // as stored: 1 or 3
};

struct FrameEntry {
  std::string group;  // "000003"
  double time;
  std::size_t n;
  ScalarType points_type;
  ScalarType connectivity_type;
  std::vector<XmfArray> arrays;
};

/// The DataItem of a dataset: its path in the file `h5_name`, XML-escaped.
std::string data_item(const FrameEntry& f, const std::string& h5_name, const std::string& dataset,
                      ScalarType type, int components) {
  std::string dims = std::to_string(f.n);
  if (components > 1) dims += " " + std::to_string(components);
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + xdmf_number_type(type) +
         "\" Precision=\"" + std::to_string(size_of(type)) + "\" Format=\"HDF\">" +
         detail::xml_escape(h5_name + ":/frames/" + f.group + "/" + dataset) + "</DataItem>";
}

/// The grids of the first `n` frames in an .xmf xmf_document wrote (their text, verbatim), or
/// nullopt when it lists fewer.
std::optional<std::string> xmf_first_grids(const std::string& xmf, std::size_t n) {
  const std::string open = "      <Grid Name=\"frame_", close = "      </Grid>\n";
  const std::size_t begin = xmf.find(open);
  if (n == 0) return std::string();
  if (begin == std::string::npos) return std::nullopt;
  std::size_t at = begin;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t c = xmf.find(close, at);
    if (c == std::string::npos) return std::nullopt;
    at = c + close.size();
  }
  return xmf.substr(begin, at - begin);
}

std::string xmf_document(const std::string& kept_grids, const std::vector<FrameEntry>& frames, const std::string& h5_name) {
  std::string x =
      "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n"
      "    <Grid Name=\"frames\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  x += kept_grids;
  for (const FrameEntry& f : frames) {
    const std::string ns = std::to_string(f.n);
    x += "      <Grid Name=\"frame_" + f.group + "\" GridType=\"Uniform\">\n";
    x += "        <Time Value=\"" + detail::format_double(f.time) + "\"/>\n";
    x += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + ns +
         "\" NodesPerElement=\"1\">\n          " +
         data_item(f, h5_name, "connectivity", f.connectivity_type, 1) + "\n        </Topology>\n";
    x += "        <Geometry GeometryType=\"XYZ\">\n          " +
         data_item(f, h5_name, "position", f.points_type, 3) + "\n        </Geometry>\n";
    for (const XmfArray& a : f.arrays)
      x += "        <Attribute Name=\"" + detail::xml_escape(a.name) + "\" AttributeType=\"" +
           (a.components == 1 ? "Scalar" : "Vector") + "\" Center=\"Node\">\n          " +
           data_item(f, h5_name, a.name, a.type, a.components) + "\n        </Attribute>\n";
    x += "      </Grid>\n";
  }
  x += "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return x;
}

}  // namespace

struct Hdf5SeriesWriter::Impl {
  std::filesystem::path file;
  std::filesystem::path xmf;
  Options options;
  Handle fid;     // declared before frames: destroyed after it
  Handle frames;  // the /frames group
  std::vector<FrameEntry> entries;
  std::size_t kept = 0;     // frames of an earlier run kept by resume_frames
  std::string kept_grids;   // their .xmf grids, verbatim

  void write_xmf() const {
    write_file_atomic(xmf, xmf_document(kept_grids, entries, file.filename().string()));
  }
  void resume(std::size_t n);
};

Hdf5SeriesWriter::Hdf5SeriesWriter(std::filesystem::path file, Options options)
    : impl_(std::make_unique<Impl>()) {
  init_hdf5();
  Impl& w = *impl_;
  w.file = std::move(file);
  w.xmf = std::filesystem::path(w.file).replace_extension(".xmf");
  w.options = std::move(options);
  if (w.options.compress && (w.options.gzip_level < 1 || w.options.gzip_level > 9))
    throw ConfigError("HDF5 gzip level " + std::to_string(w.options.gzip_level) +
                      " is outside [1, 9]");
  if (w.file.filename().empty() || w.xmf == w.file)
    throw ConfigError("HDF5 output path '" + w.file.string() + "' needs a file name like run.h5");
  const std::filesystem::path dir = w.file.has_parent_path() ? w.file.parent_path() : ".";
  std::error_code ec;
  const auto status = std::filesystem::status(dir, ec);
  if (!std::filesystem::is_directory(status))
    throw IoError("HDF5 output directory '" + dir.string() + "' " +
                  (std::filesystem::exists(status) ? "is not a directory" : "does not exist"));
  if (w.options.compress &&
      (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0 || H5Zfilter_avail(H5Z_FILTER_SHUFFLE) <= 0))
    throw IoError("HDF5 library lacks the gzip or shuffle filter; cannot compress '" +
                  w.file.string() + "'");

  if (w.options.resume_frames) {
    w.resume(*w.options.resume_frames);
    return;
  }
  const std::string what = "cannot create HDF5 file '" + w.file.string() + "'";
  w.fid = Handle(H5Fcreate(w.file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                 what);
  try {
    if (!w.options.case_text.empty()) {
      // A variable-length string lives in the global heap, so the 64 KiB limit of attributes
      // in the object header does not apply to long case files.
      Handle type(H5Tcopy(H5T_C_S1), H5Tclose, what);
      check(H5Tset_size(type.get(), H5T_VARIABLE), what);
      check(H5Tset_cset(type.get(), H5T_CSET_UTF8), what);
      Handle space(H5Screate(H5S_SCALAR), H5Sclose, what);
      Handle attr(
          H5Acreate2(w.fid.get(), "case", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
          H5Aclose, what);
      const char* text = w.options.case_text.c_str();
      check(H5Awrite(attr.get(), type.get(), &text), what);
    }
    w.frames = Handle(H5Gcreate2(w.fid.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      H5Gclose, what);
    check(H5Fflush(w.fid.get(), H5F_SCOPE_LOCAL), what);
    // The .xmf comes with the first frame: ParaView 5.11's XDMFReader crashes on a temporal
    // collection without grids. A sidecar of an older run would point into the truncated file.
    std::filesystem::remove(w.xmf, ec);
    if (ec) throw IoError("cannot remove the old '" + w.xmf.string() + "': " + ec.message());
  } catch (...) {
    w.frames.reset();
    w.fid.reset();
    std::filesystem::remove(w.file, ec);
    throw;
  }
}

void Hdf5SeriesWriter::Impl::resume(std::size_t n) {
  const std::string what = "cannot resume HDF5 file '" + file.string() + "'";
  std::error_code ec;
  if (n > 0 && !std::filesystem::exists(xmf, ec)) throw IoError(what + ": " + xmf.string() + " is missing");
  const std::string text = n > 0 ? read_file(xmf) : std::string();
  const auto grids = xmf_first_grids(text, n);
  if (!grids) throw IoError(what + ": " + xmf.string() + " lists fewer than the " + std::to_string(n) + " frames kept");
  fid = Handle(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, what);
  frames = Handle(H5Gopen2(fid.get(), "frames", H5P_DEFAULT), H5Gclose, what);
  for (std::size_t k = 0; k < n; ++k) {
    const std::string name = numbered(k, 6);
    if (H5Lexists(frames.get(), name.c_str(), H5P_DEFAULT) <= 0) throw IoError(what + ": frame " + name + " is missing");
  }
  for (std::size_t k = n;; ++k) {  // the frames written after the checkpoint go
    const std::string name = numbered(k, 6);
    if (H5Lexists(frames.get(), name.c_str(), H5P_DEFAULT) <= 0) break;
    check(H5Ldelete(frames.get(), name.c_str(), H5P_DEFAULT), what);
  }
  H5Eclear2(H5E_DEFAULT);
  check(H5Fflush(fid.get(), H5F_SCOPE_LOCAL), what);
  kept = n;
  kept_grids = *grids;
  if (n > 0) write_xmf();
}

Hdf5SeriesWriter::~Hdf5SeriesWriter() = default;
Hdf5SeriesWriter::Hdf5SeriesWriter(Hdf5SeriesWriter&&) noexcept = default;
Hdf5SeriesWriter& Hdf5SeriesWriter::operator=(Hdf5SeriesWriter&&) noexcept = default;

std::size_t Hdf5SeriesWriter::frame_count() const { return impl_->kept + impl_->entries.size(); }
const std::filesystem::path& Hdf5SeriesWriter::file_path() const { return impl_->file; }
const std::filesystem::path& Hdf5SeriesWriter::xmf_path() const { return impl_->xmf; }

std::string Hdf5SeriesWriter::write(const FrameData& frame) {
  frame.validate();
  for (const ArrayView& a : frame.arrays)
    if (a.name == "position" || a.name == "connectivity")
      throw IoError("frame array name '" + a.name + "' is reserved in HDF5 output");
  Impl& w = *impl_;
  const std::size_t n = frame.n;
  const std::string digits = numbered(w.kept + w.entries.size(), 6);
  FrameEntry entry{digits, frame.time, n, frame.points.type,
                   n > static_cast<std::size_t>(INT32_MAX) ? ScalarType::int64 : ScalarType::int32,
                   {}};
  const std::string where = w.file.string() + ":/frames/" + entry.group;
  const std::string what = "cannot write frame '" + where + "'";
  bool created = false;
  try {
    {
      Handle group(H5Gcreate2(w.frames.get(), entry.group.c_str(), H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   H5Gclose, what);
      created = true;
      Handle space(H5Screate(H5S_SCALAR), H5Sclose, what);
      Handle attr(H5Acreate2(group.get(), "time", H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT,
                             H5P_DEFAULT),
                  H5Aclose, what);
      check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &frame.time), what);
      write_dataset(group.get(), "position", frame.points.type, frame.points.components,
                    frame.points.data, n, w.options, where);
      for (const ArrayView& a : frame.arrays) {
        write_dataset(group.get(), a.name, a.type, a.components, a.data, n, w.options, where);
        entry.arrays.push_back({a.name, a.type, a.components == 1 ? 1 : 3});
      }
      const FrameEntry* previous = w.entries.empty() ? nullptr : &w.entries.back();
      if (previous && previous->n == n && previous->connectivity_type == entry.connectivity_type) {
        // Same point count as the previous frame: share its connectivity instead of a copy.
        const std::string target = previous->group + "/connectivity";
        check(H5Lcreate_hard(w.frames.get(), target.c_str(), group.get(), "connectivity",
                             H5P_DEFAULT, H5P_DEFAULT),
              what);
      } else if (entry.connectivity_type == ScalarType::int32) {
        std::vector<std::int32_t> ids(n);
        std::iota(ids.begin(), ids.end(), 0);
        write_dataset(group.get(), "connectivity", ScalarType::int32, 1, ids.data(), n,
                      w.options, where);
      } else {
        std::vector<std::int64_t> ids(n);
        std::iota(ids.begin(), ids.end(), std::int64_t{0});
        write_dataset(group.get(), "connectivity", ScalarType::int64, 1, ids.data(), n,
                      w.options, where);
      }
    }
    check(H5Fflush(w.fid.get(), H5F_SCOPE_LOCAL), what);
    w.entries.push_back(std::move(entry));
    try {
      w.write_xmf();
    } catch (...) {
      w.entries.pop_back();
      throw;
    }
  } catch (...) {
    // Best effort: unlink the unfinished group so the file holds finished frames only.
    if (created) {
      H5Ldelete(w.frames.get(), digits.c_str(), H5P_DEFAULT);
      H5Fflush(w.fid.get(), H5F_SCOPE_LOCAL);
      H5Eclear2(H5E_DEFAULT);
    }
    throw;
  }
  return "/frames/" + digits;
}

// ---- checkpoints -------------------------------------------------------------------------

namespace {

constexpr const char* checkpoint_format = "unisph checkpoint";
constexpr std::int64_t checkpoint_format_version = 1;

/// FNV-1a over bytes, continued from h.
std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < n; ++k) h = (h ^ p[k]) * 1099511628211ULL;
  return h;
}

std::uint64_t checkpoint_checksum(const Checkpoint& c) {
  std::uint64_t h = 14695981039346656037ULL;
  h = fnv1a(h, c.case_text.data(), c.case_text.size());
  for (const auto* v : {&c.state.numbers, &c.run, &c.frame_times}) h = fnv1a(h, v->data(), v->size() * sizeof(double));
  for (const StateField& f : c.state.fields) {
    h = fnv1a(h, f.name.data(), f.name.size());
    h = fnv1a(h, &f.type, sizeof f.type);
    h = fnv1a(h, &f.elements, sizeof f.elements);
    h = fnv1a(h, f.bytes.data(), f.bytes.size());
  }
  return h;
}

void write_raw(hid_t loc, const std::string& name, hid_t type, const void* data, std::size_t n, const std::string& what) {
  const hsize_t dims[1] = {static_cast<hsize_t>(n)};
  Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose, what);
  Handle dset(H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, what);
  if (n > 0) check(H5Dwrite(dset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
}

void write_int_attr(hid_t loc, const char* name, std::int64_t value, const std::string& what) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, what);
  Handle attr(H5Acreate2(loc, name, H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, what);
  check(H5Awrite(attr.get(), H5T_NATIVE_INT64, &value), what);
}

void write_text(hid_t loc, const char* name, const std::string& value, const std::string& what) {
  write_raw(loc, name, H5T_NATIVE_UCHAR, value.data(), value.size(), what);
}

/// Reads a 1-D dataset of `type` and element size `size` into bytes; ConfigError if missing.
std::vector<unsigned char> read_raw(hid_t loc, const std::string& name, hid_t type, std::size_t size,
                                    const std::string& where) {
  if (H5Lexists(loc, name.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ConfigError(where + ": no dataset '" + name + "' (not a complete unisph checkpoint)");
  }
  const std::string what = where + ": cannot read '" + name + "'";
  Handle dset(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, what);
  Handle space(H5Dget_space(dset.get()), H5Sclose, what);
  hsize_t dims[1] = {0};
  if (H5Sget_simple_extent_ndims(space.get()) != 1) throw ConfigError(what + ": not a 1-D dataset");
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  std::vector<unsigned char> out(static_cast<std::size_t>(dims[0]) * size);
  if (!out.empty() && H5Dread(dset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw ConfigError(what + ": " + hdf5_error());
  return out;
}

std::vector<double> read_doubles(hid_t loc, const std::string& name, const std::string& where) {
  const auto bytes = read_raw(loc, name, H5T_NATIVE_DOUBLE, sizeof(double), where);
  std::vector<double> v(bytes.size() / sizeof(double));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), bytes.size());
  return v;
}

std::string read_string(hid_t loc, const std::string& name, const std::string& where) {
  const auto bytes = read_raw(loc, name, H5T_NATIVE_UCHAR, 1, where);
  return std::string(bytes.begin(), bytes.end());
}

std::int64_t read_int_attr(hid_t loc, const char* name, const std::string& where) {
  if (H5Aexists(loc, name) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ConfigError(where + ": no attribute '" + name + "' (not a unisph checkpoint)");
  }
  const std::string what = where + ": cannot read attribute '" + std::string(name) + "'";
  Handle attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose, what);
  std::int64_t value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &value) < 0) throw ConfigError(what + ": " + hdf5_error());
  return value;
}

}  // namespace

void write_checkpoint(const std::filesystem::path& file, const Checkpoint& c) {
  init_hdf5();
  const std::filesystem::path temp = file.string() + ".tmp";
  const std::string what = "cannot write checkpoint " + file.string();
  try {
    {
      Handle fid(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, what);
      const hid_t root = fid.get();
      write_text(root, "format", checkpoint_format, what);
      write_int_attr(root, "format_version", checkpoint_format_version, what);
      write_text(root, "version", c.unisph_version, what);
      write_int_attr(root, "state_layout", c.state.layout, what);
      write_int_attr(root, "checksum", static_cast<std::int64_t>(checkpoint_checksum(c)), what);
      write_text(root, "case", c.case_text, what);
      write_raw(root, "numbers", H5T_NATIVE_DOUBLE, c.state.numbers.data(), c.state.numbers.size(), what);
      write_raw(root, "run", H5T_NATIVE_DOUBLE, c.run.data(), c.run.size(), what);
      write_raw(root, "frame_times", H5T_NATIVE_DOUBLE, c.frame_times.data(), c.frame_times.size(), what);
      write_int_attr(root, "fields", static_cast<std::int64_t>(c.state.fields.size()), what);
      Handle group(H5Gcreate2(root, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, what);
      for (std::size_t k = 0; k < c.state.fields.size(); ++k) {
        const StateField& f = c.state.fields[k];
        const std::string digits = numbered(k, 3);
        write_raw(group.get(), digits, H5T_NATIVE_UCHAR, f.bytes.data(), f.bytes.size(), what);
        write_raw(group.get(), digits + "_name", H5T_NATIVE_UCHAR, f.name.data(), f.name.size(), what);
        const std::int64_t meta[2] = {f.type, f.elements};
        write_raw(group.get(), digits + "_meta", H5T_NATIVE_INT64, meta, 2, what);
      }
      group.reset();
      check(H5Fflush(root, H5F_SCOPE_LOCAL), what);
      if (H5Fclose(fid.get()) < 0) throw IoError(what + ": " + hdf5_error());
      (void)fid.release();
    }
    std::error_code ec;
    std::filesystem::rename(temp, file, ec);
    if (ec) throw IoError(what + ": " + ec.message());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(temp, ec);
    throw;
  }
}

Checkpoint read_checkpoint(const std::filesystem::path& file) {
  init_hdf5();
  const std::string where = "checkpoint " + file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw IoError(where + ": no such file");
  if (H5Fis_hdf5(file.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ConfigError(where + ": not an HDF5 file (truncated or not a checkpoint)");
  }
  Handle fid(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, where);
  const hid_t root = fid.get();
  if (read_string(root, "format", where) != checkpoint_format) throw ConfigError(where + ": not a unisph checkpoint");
  const std::int64_t fv = read_int_attr(root, "format_version", where);
  if (fv != checkpoint_format_version)
    throw ConfigError(where + ": checkpoint format " + std::to_string(fv) + ", this build reads " +
                      std::to_string(checkpoint_format_version));
  Checkpoint c;
  c.unisph_version = read_string(root, "version", where);
  c.state.layout = read_int_attr(root, "state_layout", where);
  const auto checksum = static_cast<std::uint64_t>(read_int_attr(root, "checksum", where));
  c.case_text = read_string(root, "case", where);
  c.state.numbers = read_doubles(root, "numbers", where);
  c.run = read_doubles(root, "run", where);
  c.frame_times = read_doubles(root, "frame_times", where);
  const std::int64_t nfields = read_int_attr(root, "fields", where);
  if (H5Lexists(root, "fields", H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw ConfigError(where + ": no group 'fields' (not a complete unisph checkpoint)");
  }
  Handle group(H5Gopen2(root, "fields", H5P_DEFAULT), H5Gclose, where);
  for (std::int64_t k = 0; k < nfields && k < 100000; ++k) {
    const std::string digits = numbered(static_cast<std::size_t>(k), 3);
    StateField f;
    const auto bytes = read_raw(group.get(), digits, H5T_NATIVE_UCHAR, 1, where);
    f.bytes.assign(bytes.begin(), bytes.end());
    f.name = read_string(group.get(), digits + "_name", where);
    const auto meta = read_raw(group.get(), digits + "_meta", H5T_NATIVE_INT64, sizeof(std::int64_t), where);
    if (meta.size() != 2 * sizeof(std::int64_t)) throw ConfigError(where + ": field " + f.name + " is damaged");
    std::int64_t m[2];
    std::memcpy(m, meta.data(), sizeof m);
    f.type = static_cast<int>(m[0]);
    f.elements = m[1];
    c.state.fields.push_back(std::move(f));
  }
  if (checkpoint_checksum(c) != checksum) throw ConfigError(where + ": the checksum does not match (the file is damaged)");
  return c;
}

}  // namespace unisph::io
