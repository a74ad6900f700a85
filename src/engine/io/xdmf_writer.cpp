#include "soil_dem/io/xdmf_writer.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "soil_dem/core/types.h"

namespace soil_dem::io {

namespace {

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

}  // namespace

std::string xdmf_path_for(const std::string& h5_path) {
  const std::size_t slash = h5_path.find_last_of('/');
  const std::size_t dot = h5_path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return h5_path + ".xmf";
  return h5_path.substr(0, dot) + ".xmf";
}

void write_xdmf(const std::string& xmf_path, const std::string& h5, const std::vector<XdmfFrame>& frames) {
  std::ostringstream os;
  os.precision(17);
  os << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
     << "<Xdmf Version=\"3.0\">\n  <Domain>\n"
     << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfFrame& f : frames) {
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
  }
  os << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  const std::string tmp = xmf_path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << os.str();
    if (!out.flush()) throw Error(tmp + ": cannot write the XDMF sidecar");
  }
  if (std::rename(tmp.c_str(), xmf_path.c_str()) != 0) throw Error(xmf_path + ": cannot write the XDMF sidecar");
}

}  // namespace soil_dem::io
