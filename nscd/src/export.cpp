// SPDX-License-Identifier: MIT
#include "grainflow/nscd/export.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <memory>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/h5.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/nscd/sim_file.hpp"

namespace grainflow::nscd {
namespace fs = std::filesystem;

namespace {
double floor_y_mm(const fs::path& sim_h5);
void probe_floor_y_mm(const std::string& sim_h5) { (void)floor_y_mm(sim_h5); }

double floor_y_mm(const fs::path& sim_h5) {
  h5::validate_in_worker(sim_h5, probe_floor_y_mm, "grainflow simulate");
  H5::H5File f = h5::open_read(sim_h5);
  return h5::read_double_attribute(f.openGroup("parameters"), "floor_y_mm");
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
}  // namespace

void write_extended_xyz(const fs::path& sim_h5, const fs::path& xyz) {
  const SimReader reader(sim_h5);
  const SimInfo& info = reader.info();
  const double y0 = floor_y_mm(sim_h5);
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

void write_xdmf(const fs::path& sim_h5, const fs::path& xdmf) {
  const SimReader reader(sim_h5);
  const std::size_t n = reader.info().particle_count, frames = reader.frame_count();
  // The XDMF refers to sim.h5 by a path relative to itself, so the pair can be moved together.
  const fs::path h5_ref = fs::relative(fs::absolute(sim_h5), fs::absolute(xdmf).parent_path());
  const std::string h5 = h5_ref.string();
  AtomicOutput out(xdmf);
  std::ofstream x(out.temp_path());
  x << std::setprecision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n"
    << "  <Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  auto slab = [&](const std::string& dataset, std::size_t k) {
    x << "     <DataItem ItemType=\"HyperSlab\" Dimensions=\"" << n << " 3\" Type=\"HyperSlab\">\n"
      << "      <DataItem Dimensions=\"3 3\" Format=\"XML\">" << k << " 0 0  1 1 1  1 " << n << " 3</DataItem>\n"
      << "      <DataItem Dimensions=\"" << frames << " " << n << " 3\" NumberType=\"Float\" Precision=\"8\" "
      << "Format=\"HDF\">" << h5 << ":" << dataset << "</DataItem>\n     </DataItem>\n";
  };
  for (std::size_t k = 0; k < frames; ++k) {
    const SimFrame fr = reader.frame(k);  // for the time only; the data stay in sim.h5
    x << "   <Grid Name=\"frame" << k << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << fr.time_s << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n";
    slab("/particles/grains/position/value", k);
    x << "    </Geometry>\n    <Attribute Name=\"velocity_mm_s\" AttributeType=\"Vector\" Center=\"Node\">\n";
    slab("/particles/grains/velocity/value", k);
    x << "    </Attribute>\n    <Attribute Name=\"radius_mm\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << n << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5
      << ":/particles/grains/radius</DataItem>\n    </Attribute>\n   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  x.close();
  if (!x) throw InputError("cannot write '" + xdmf.string() + "' (disk full?)");
  out.commit();
}

}  // namespace grainflow::nscd
