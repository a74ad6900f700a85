#include "soil_dem/io/xdmf_writer.h"

#include <cstdio>
#include <sstream>
#include <utility>

#include "soil_dem/core/types.h"

namespace soil_dem::io {

namespace {

constexpr const char* kHeader =
    "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    "<Xdmf Version=\"3.0\">\n  <Domain>\n"
    "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
constexpr const char* kTail = "    </Grid>\n  </Domain>\n</Xdmf>\n";

void data_item(std::ostream& os, const std::string& h5, const std::string& path, std::size_t rows, int cols,
               const char* number_type, int precision) {
  os << "          <DataItem Format=\"HDF\" NumberType=\"" << number_type << "\" Precision=\"" << precision
     << "\" Dimensions=\"" << rows;
  if (cols > 1) os << " " << cols;
  os << "\">" << h5 << ":" << path << "</DataItem>\n";
}

void attribute(std::ostream& os, const std::string& h5, const XdmfFrame& f, const std::string& name, int cols,
               const char* number_type, int precision) {
  os << "        <Attribute Name=\"" << name << "\" AttributeType=\"" << (cols == 3 ? "Vector" : "Scalar")
     << "\" Center=\"Node\">\n";
  data_item(os, h5, f.group + "/" + name, f.rows, cols, number_type, precision);
  os << "        </Attribute>\n";
}

std::string grid(const std::string& h5, const XdmfFrame& f) {
  std::ostringstream os;
  os.precision(17);
  os << "      <Grid Name=\"" << f.group << "\" GridType=\"Uniform\">\n"
     << "        <Time Value=\"" << f.time << "\"/>\n"
     << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << f.rows << "\"/>\n"
     << "        <Geometry GeometryType=\"XYZ\">\n";
  data_item(os, h5, f.group + "/position", f.rows, 3, "Float", 8);
  os << "        </Geometry>\n";
  attribute(os, h5, f, "velocity", 3, "Float", 8);
  attribute(os, h5, f, "angular_velocity", 3, "Float", 8);
  attribute(os, h5, f, "force", 3, "Float", 8);
  attribute(os, h5, f, "radius", 1, "Float", 8);
  attribute(os, h5, f, "material", 1, "UInt", 2);
  attribute(os, h5, f, "id", 1, "Int", 8);
  os << "      </Grid>\n";
  return os.str();
}

}  // namespace

std::string xdmf_path_for(const std::string& h5_path) {
  const std::size_t slash = h5_path.find_last_of('/');
  const std::size_t dot = h5_path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return h5_path + ".xmf";
  return h5_path.substr(0, dot) + ".xmf";
}

XdmfSidecar::XdmfSidecar(std::string xmf_path, std::string h5_reference, const std::vector<XdmfFrame>& frames)
    : path_(std::move(xmf_path)), h5_(std::move(h5_reference)) {
  const std::string tmp = path_ + ".tmp";
  std::FILE* out = std::fopen(tmp.c_str(), "wb");
  if (!out) throw Error(tmp + ": cannot write the XDMF sidecar");
  std::string text = kHeader;
  for (const XdmfFrame& f : frames) text += grid(h5_, f);
  tail_offset_ = static_cast<long>(text.size());
  text += kTail;
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  if (std::fclose(out) != 0 || !written) throw Error(tmp + ": cannot write the XDMF sidecar");
  if (std::rename(tmp.c_str(), path_.c_str()) != 0) throw Error(path_ + ": cannot write the XDMF sidecar");
  file_ = std::fopen(path_.c_str(), "r+b");
  if (!file_) throw Error(path_ + ": cannot reopen the XDMF sidecar for appending");
  frames_ = static_cast<long>(frames.size());
}

XdmfSidecar::~XdmfSidecar() {
  if (file_) std::fclose(file_);
}

void XdmfSidecar::append(const XdmfFrame& frame) {
  buffer_ = grid(h5_, frame);
  const long next_tail = tail_offset_ + static_cast<long>(buffer_.size());
  buffer_ += kTail;
  if (std::fseek(file_, tail_offset_, SEEK_SET) != 0 ||
      std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size() || std::fflush(file_) != 0)
    throw Error(path_ + ": cannot append frame " + frame.group + " to the XDMF sidecar");
  tail_offset_ = next_tail;
  ++frames_;
}

}  // namespace soil_dem::io
