#include "hf/xdmf.hpp"
#include "hf/errors.hpp"
#include "hf/replace_file.hpp"
#include <cstdio>
#include <cstring>
#include <sstream>
#include <utility>
#include <vector>

namespace hf {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

std::string time_tag(double time) {
  return std::isnan(time) ? "" : "  <Time Value=\"" + num(time) + "\"/>\n";
}

std::string attributes_xml(const std::vector<XdmfAttribute>& attributes, const std::string& dims) {
  std::ostringstream s;
  for (const auto& a : attributes) {
    const bool vec = a.components > 1;
    s << "  <Attribute Name=\"" << a.name << "\" AttributeType=\"" << (vec ? "Vector" : "Scalar")
      << "\" Center=\"" << (a.cell ? "Cell" : "Node") << "\">\n"
      << "    <DataItem Dimensions=\"" << dims << (vec ? " " + std::to_string(a.components) : "")
      << "\" NumberType=\"" << a.number_type << "\" Precision=\"" << a.precision
      << "\" Format=\"HDF\">" << a.dataset << "</DataItem>\n  </Attribute>\n";
  }
  return s.str();
}

} // namespace

std::string lattice_grid(const std::string& name, std::size_t nx, std::size_t ny, double dx,
                         double x0, double y0, const std::vector<XdmfAttribute>& attributes,
                         double time) {
  const std::string dims = "1 " + std::to_string(ny) + " " + std::to_string(nx);
  std::ostringstream s;
  s << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << time_tag(time) << "  <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << dims
    << "\"/>\n"
    << "  <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
    << "    <DataItem Name=\"Origin\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
       "Format=\"XML\">"
    << num(-0.5 * dx) << " " << num(y0) << " " << num(x0) << "</DataItem>\n"
    << "    <DataItem Name=\"Spacing\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
       "Format=\"XML\">"
    << num(dx) << " " << num(dx) << " " << num(dx) << "</DataItem>\n"
    << "  </Geometry>\n"
    << attributes_xml(attributes, dims) << "</Grid>\n";
  return s.str();
}

std::string points_grid(const std::string& name, std::size_t n, const std::string& xy,
                        const std::string& conn, const std::vector<XdmfAttribute>& attributes,
                        double time) {
  const std::string ns = std::to_string(n);
  std::ostringstream s;
  s << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << time_tag(time) << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << ns
    << "\" NodesPerElement=\"1\">\n"
    << "    <DataItem Dimensions=\"" << ns
    << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << conn
    << "</DataItem>\n  </Topology>\n"
    << "  <Geometry GeometryType=\"XY\">\n    <DataItem Dimensions=\"" << ns
    << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << xy
    << "</DataItem>\n  </Geometry>\n"
    << attributes_xml(attributes, ns) << "</Grid>\n";
  return s.str();
}

std::string polyline_grid(const std::string& name, std::size_t n, std::size_t lines,
                          const std::string& xy, const std::string& pairs,
                          const std::vector<XdmfAttribute>& attributes, double time) {
  const std::string ns = std::to_string(n), ls = std::to_string(lines);
  std::ostringstream s;
  s << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << time_tag(time) << "  <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << ls
    << "\" NodesPerElement=\"2\">\n"
    << "    <DataItem Dimensions=\"" << ls
    << " 2\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << pairs
    << "</DataItem>\n  </Topology>\n"
    << "  <Geometry GeometryType=\"XY\">\n    <DataItem Dimensions=\"" << ns
    << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << xy
    << "</DataItem>\n  </Geometry>\n"
    << attributes_xml(attributes, ls) << "</Grid>\n";
  return s.str();
}

std::string spatial_collection(const std::string& name, const std::vector<std::string>& grids,
                               double time) {
  std::string s = "<Grid Name=\"" + name +
                  "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n" + time_tag(time);
  for (const auto& g : grids) s += g;
  return s + "</Grid>\n";
}

std::string xml_fault(const std::string& xml) {
  std::vector<std::string> open;
  std::size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    // Comments, declarations and character data are passed whole: quotes mean nothing in them.
    bool skipped = false;
    for (const auto& [open_text, close_text] :
         {std::pair<const char*, const char*>{"<!--", "-->"}, {"<![CDATA[", "]]>"}, {"<?", "?>"}})
      if (xml.compare(i, std::strlen(open_text), open_text) == 0) {
        const std::size_t end = xml.find(close_text, i + std::strlen(open_text));
        if (end == std::string::npos)
          return std::string(open_text) + " from offset " + std::to_string(i) + " never ends";
        i = end + std::strlen(close_text);
        skipped = true;
        break;
      }
    if (skipped) continue;
    // The tag's end: the first '>' outside quotes.
    std::size_t end = i + 1;
    char quote = 0;
    for (; end < xml.size() && (quote || xml[end] != '>'); ++end)
      if (quote ? xml[end] == quote : xml[end] == '"' || xml[end] == '\'')
        quote = quote ? 0 : xml[end];
    if (end >= xml.size()) return "a tag from offset " + std::to_string(i) + " never ends";
    const std::string tag = xml.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty()) return "an empty tag <>";
    if (tag[0] == '!') continue; // a document type
    const bool closing = tag[0] == '/', empty = tag.back() == '/';
    const std::size_t from = closing ? 1 : 0;
    const std::string name = tag.substr(from, tag.find_first_of(" \t\n\r/", from) - from);
    if (name.empty()) return "a tag without a name: <" + tag + ">";
    if (closing) {
      if (open.empty() || open.back() != name)
        return "</" + name + "> closes " + (open.empty() ? "nothing" : "<" + open.back() + ">");
      open.pop_back();
    } else if (!empty) {
      open.push_back(name);
    }
  }
  return open.empty() ? "" : "<" + open.back() + "> is never closed";
}

void write_xdmf(const std::string& path, const std::string& name,
                const std::vector<std::string>& steps) {
  std::string text = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf "
                     "Version=\"2.0\">\n<Domain>\n<Grid Name=\"" +
                     name + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : steps) text += s;
  replace_file(path, text + "</Grid>\n</Domain>\n</Xdmf>\n", "XDMF file");
}

} // namespace hf
