#include "frames.hpp"

#include <algorithm>

#include "unisph/io/hdf5_writer.hpp"
#include "unisph/io/vtk_writer.hpp"

namespace unisph::cli {

namespace {
bool wants(const io::Case& c, io::OutputFormat f) {
  return std::find(c.output.formats.begin(), c.output.formats.end(), f) != c.output.formats.end();
}
}  // namespace

FrameSeries::FrameSeries(const std::filesystem::path& dir, const io::Case& c, const std::string& case_text,
                         const std::vector<double>* resume) {
  if (wants(c, io::OutputFormat::vtk)) {
    io::VtkWriterOptions o;
    o.compress = c.output.compress;
    vtk_ = std::make_unique<io::VtkSeriesWriter>(dir, "frames", o);
    if (resume) vtk_->resume(*resume);
  }
  if (wants(c, io::OutputFormat::hdf5)) {
    io::Hdf5WriterOptions o;
    if (resume) o.resume_frames = resume->size();
    o.compress = c.output.compress;
    o.case_text = case_text;
    hdf5_ = std::make_unique<io::Hdf5SeriesWriter>(dir / "frames.h5", o);
  }
  if (resume) times_ = *resume;
}

FrameSeries::~FrameSeries() = default;

void FrameSeries::write(const io::FrameData& frame) {
  if (vtk_) vtk_->write(frame);
  if (hdf5_) hdf5_->write(frame);
  times_.push_back(frame.time);
}

std::vector<std::filesystem::path> FrameSeries::index_files() const {
  std::vector<std::filesystem::path> files;
  if (vtk_) files.push_back(vtk_->pvd_path());
  if (hdf5_) files.push_back(hdf5_->xmf_path());
  return files;
}

}  // namespace unisph::cli
