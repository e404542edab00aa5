// SPDX-License-Identifier: MIT
#include "grainflow/nscd/export.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <memory>
#include <string>
#include <vector>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/nscd/sim_file.hpp"

namespace grainflow::nscd {
namespace fs = std::filesystem;

namespace {
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
}  // namespace

void write_extended_xyz(const fs::path& sim_h5, const fs::path& xyz) {
  const SimReader reader(sim_h5);
  const SimInfo& info = reader.info();
  const double y0 = read_floor_y_mm(sim_h5);
  AtomicOutput out(xyz);
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(out.temp_path().c_str(), "w"));
  if (!f) throw InputError("cannot write '" + xyz.string() + "'");
  for (std::size_t k = 0; k < reader.frame_count(); ++k) {
    check_interrupted();
    const SimFrame fr = reader.frame(k);
    std::fprintf(f.get(), "%zu\n", info.particle_count);
    std::fprintf(f.get(),
                 "Lattice=\"%.17g 0 0 0 %.17g 0 0 0 %.17g\" Origin=\"%.17g %.17g 0\" "
                 "Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1 Time=%.17g Step=%lld PunchBottomY=%.17g "
                 "pbc=\"F F F\"\n",
                 info.box_length_mm, info.box_height_mm, info.box_thickness_mm, -0.5 * info.box_length_mm, y0,
                 fr.time_s, fr.step, fr.punch_bottom_y_mm);
    for (std::size_t i = 0; i < info.particle_count; ++i)
      std::fprintf(f.get(), "%zu %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", i, fr.position_mm[3 * i],
                   fr.position_mm[3 * i + 1], fr.position_mm[3 * i + 2], fr.velocity_mm_s[3 * i],
                   fr.velocity_mm_s[3 * i + 1], fr.velocity_mm_s[3 * i + 2], info.radius_mm[i]);
  }
  if (std::fflush(f.get()) != 0) throw InputError("cannot write '" + xyz.string() + "' (disk full?)");
  f.reset();
  out.commit();
}

namespace {
constexpr const char* kViews = "xdmf";

std::string frame_view(std::size_t k, const char* what) {
  char name[64];
  std::snprintf(name, sizeof name, "/xdmf/frame_%06zu/%s", k, what);
  return name;
}

/// A virtual dataset `name` (N × 3) that is frame `k` of the (frames × N × 3) dataset `source` of the same file:
/// a view, no data copied.
void create_frame_view(H5::H5File& file, const std::string& name, const std::string& source, std::size_t k,
                       std::size_t n, std::size_t frames) {
  const hsize_t view_dims[2] = {n, 3}, source_dims[3] = {frames, n, 3};
  const hsize_t start[3] = {k, 0, 0}, count[3] = {1, n, 3};
  const hid_t view_space = H5Screate_simple(2, view_dims, nullptr);
  const hid_t source_space = H5Screate_simple(3, source_dims, nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  herr_t status = H5Sselect_hyperslab(source_space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  if (status >= 0) status = H5Pset_virtual(dcpl, view_space, ".", source.c_str(), source_space);
  if (status >= 0) status = H5Pset_create_intermediate_group(lcpl, 1);
  hid_t ds = status >= 0
                 ? H5Dcreate2(file.getId(), name.c_str(), H5T_NATIVE_DOUBLE, view_space, lcpl, dcpl, H5P_DEFAULT)
                 : H5I_INVALID_HID;
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(lcpl);
  H5Pclose(dcpl);
  H5Sclose(source_space);
  H5Sclose(view_space);
  if (ds < 0) throw InputError("cannot add the view '" + name + "' of " + source + " to '" + file.getFileName() + "'");
}

/// /xdmf in sim.h5: for every frame, views of that frame's positions and velocities, and the vertex list of the
/// Polyvertex topology (0 … N−1). XDMF readers such as meshio read whole datasets only (no HyperSlab), so each
/// frame needs a dataset of its own; virtual datasets give that without copying the data. Replaced if present.
void write_frame_views(const fs::path& sim_h5, std::size_t n, std::size_t frames) {
  h5::silence_errors();
  try {
    H5::H5File file(sim_h5.string(), H5F_ACC_RDWR);
    if (file.nameExists(kViews)) file.unlink(kViews);
    H5::Group views = file.createGroup(kViews);
    std::vector<long long> vertices(n);
    for (std::size_t i = 0; i < n; ++i) vertices[i] = static_cast<long long>(i);
    const hsize_t vdims[2] = {n, 1};
    H5::DataSpace vspace(2, vdims);
    H5::DataSet vds = views.createDataSet("vertices", H5::PredType::NATIVE_LLONG, vspace);
    vds.write(vertices.data(), H5::PredType::NATIVE_LLONG);
    vds.close();
    vspace.close();
    views.close();
    for (std::size_t k = 0; k < frames; ++k) {
      create_frame_view(file, frame_view(k, "position"), "/particles/grains/position/value", k, n, frames);
      create_frame_view(file, frame_view(k, "velocity"), "/particles/grains/velocity/value", k, n, frames);
    }
    file.close();
  } catch (const H5::Exception& e) {
    throw InputError("cannot add the XDMF views to '" + sim_h5.string() + "': " + e.getDetailMsg());
  }
}

/// A DataItem of a whole HDF5 dataset of sim.h5 (XDMF 3 names; `dims` as XDMF writes them, slowest first).
std::string hdf_item(const std::string& h5, const std::string& dataset, const std::string& dims, bool integer) {
  return "<DataItem Dimensions=\"" + dims + "\" DataType=\"" + (integer ? "Int" : "Float") +
         "\" Precision=\"8\" Format=\"HDF\">" + h5 + ":" + dataset + "</DataItem>";
}
}  // namespace

void write_xdmf(const fs::path& sim_h5, const fs::path& xdmf) {
  std::size_t n = 0, frames = 0;
  std::vector<double> time_s;
  {
    const SimReader reader(sim_h5);  // validates the file, and the times of the frames go into the XML
    n = reader.info().particle_count;
    frames = reader.frame_count();
    for (std::size_t k = 0; k < frames; ++k) time_s.push_back(reader.frame(k).time_s);
  }
  write_frame_views(sim_h5, n, frames);
  // The XDMF refers to sim.h5 by a path relative to itself, so the pair can be moved together.
  const fs::path h5_ref = fs::relative(fs::absolute(sim_h5), fs::absolute(xdmf).parent_path());
  const std::string h5 = h5_ref.string(), nn = std::to_string(n);
  AtomicOutput out(xdmf);
  std::ofstream x(out.temp_path());
  x << std::setprecision(17);
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < frames; ++k) {
    const std::string pos = hdf_item(h5, frame_view(k, "position"), nn + " 3", false);
    x << "   <Grid Name=\"frame" << k << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << time_s[k] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">"
      << hdf_item(h5, "/xdmf/vertices", nn + " 1", true) << "</Topology>\n"
      << "    <Geometry GeometryType=\"XYZ\">" << pos << "</Geometry>\n"
      << "    <Attribute Name=\"position_mm\" AttributeType=\"Vector\" Center=\"Node\">" << pos << "</Attribute>\n"
      << "    <Attribute Name=\"velocity_mm_s\" AttributeType=\"Vector\" Center=\"Node\">"
      << hdf_item(h5, frame_view(k, "velocity"), nn + " 3", false) << "</Attribute>\n"
      << "    <Attribute Name=\"radius_mm\" AttributeType=\"Scalar\" Center=\"Node\">"
      << hdf_item(h5, "/particles/grains/radius", nn, false) << "</Attribute>\n   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  x.close();
  if (!x) throw InputError("cannot write '" + xdmf.string() + "' (disk full?)");
  out.commit();
}

}  // namespace grainflow::nscd
