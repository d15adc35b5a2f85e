// XDMF files that ParaView opens directly (BUILD_AND_OUTPUT.md): the lattice as a one-layer
// 3DCoRectMesh in the x-y plane, particles as Polyvertex with explicit connectivity, bonds as
// Polyline, all in a Temporal collection. The .xmf is rewritten whole at every output.
#pragma once
#include <cmath>
#include <string>
#include <vector>

namespace hf {

struct XdmfAttribute {
  std::string name;
  std::string dataset;               // "lbm.h5:/fields/00000100/rho"
  int components = 1;                // 1 (Scalar) or 3 (Vector)
  std::string number_type = "Float"; // Float, Int or UChar
  int precision = 8;
  bool cell = false; // cell-centred (bonds) rather than node-centred
};

// A lattice of nx * ny sites at spacing dx with its first site at (x0, y0), drawn at z = -dx/2.
std::string lattice_grid(const std::string& name, std::size_t nx, std::size_t ny, double dx,
                         double x0, double y0, const std::vector<XdmfAttribute>& attributes,
                         double time = NAN);
// n points with coordinates (n, 2) in `xy`, one Polyvertex cell each (`conn`: 0..n-1).
std::string points_grid(const std::string& name, std::size_t n, const std::string& xy,
                        const std::string& conn, const std::vector<XdmfAttribute>& attributes,
                        double time = NAN);
// `lines` two-point Polylines over n points; `pairs` is a (lines, 2) index dataset.
std::string polyline_grid(const std::string& name, std::size_t n, std::size_t lines,
                          const std::string& xy, const std::string& pairs,
                          const std::vector<XdmfAttribute>& attributes, double time = NAN);
// Several grids shown together at one time.
std::string spatial_collection(const std::string& name, const std::vector<std::string>& grids,
                               double time);

// Empty if the tags of `xml` nest (every element closed in order, quotes, comments and character
// data closed; not a full check of XML), else what is wrong: a solver's grid goes into run.xmf as
// it comes, so a broken one would leave a file no reader opens.
std::string xml_fault(const std::string& xml);

// Writes a Temporal collection of one grid per output to `path`, through a temporary file and a
// rename, so the file on disk is always whole.
void write_xdmf(const std::string& path, const std::string& name,
                const std::vector<std::string>& steps);

} // namespace hf
