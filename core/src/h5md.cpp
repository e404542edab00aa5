// SPDX-License-Identifier: MIT
#include "grainflow/core/internal/h5md.hpp"

#include <algorithm>
#include <cmath>

#include "grainflow/core/errors.hpp"

namespace grainflow::h5 {

std::string describe(const H5::Exception& e) { return e.getFuncName() + ": " + e.getDetailMsg(); }

H5::DataSet create_extendable(H5::Group& group, const std::string& name, const H5::PredType& type,
                              const std::vector<hsize_t>& row) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
  for (hsize_t r : row) {
    dims.push_back(r);
    maxdims.push_back(r);
    chunk.push_back(std::max<hsize_t>(r, 1));
  }
  if (row.empty()) chunk[0] = 1024;
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
  H5::DSetCreatPropList props;
  props.setChunk(static_cast<int>(chunk.size()), chunk.data());
  H5::DataSet ds = group.createDataSet(name, type, space, props);
  props.close();
  space.close();
  return ds;
}

void append_rows(H5::DataSet& ds, const void* data, const H5::PredType& type, hsize_t rows) {
  if (rows == 0) return;
  H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  space.getSimpleExtentDims(dims.data());
  const hsize_t old_rows = dims[0];
  dims[0] = old_rows + rows;
  ds.extend(dims.data());
  H5::DataSpace file_space = ds.getSpace();
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = old_rows;
  count[0] = rows;
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace mem_space(rank, count.data());
  ds.write(data, type, mem_space, file_space);
  mem_space.close();
  file_space.close();
  space.close();
}

namespace {
std::vector<hsize_t> dims_of(const H5::DataSet& ds) {
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  return dims;
}
}  // namespace

hsize_t rows_of(const H5::DataSet& ds) {
  const std::vector<hsize_t> dims = dims_of(ds);
  return dims.empty() ? 0 : dims[0];
}

std::size_t row_values(const H5::DataSet& ds) {
  const std::vector<hsize_t> dims = dims_of(ds);
  std::size_t n = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) n *= static_cast<std::size_t>(dims[k]);
  return n;
}

void truncate_rows(H5::DataSet ds, hsize_t rows) {
  std::vector<hsize_t> dims = dims_of(ds);
  if (dims[0] > rows) {
    dims[0] = rows;
    ds.extend(dims.data());  // H5Dset_extent semantics in the C++ API: shrinking is allowed
  }
}

void read_row(const H5::DataSet& ds, hsize_t index, const H5::PredType& type, void* out, std::size_t out_values) {
  H5::DataSpace file_space = ds.getSpace();
  const int rank = file_space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  file_space.getSimpleExtentDims(dims.data());
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = index;
  count[0] = 1;
  std::size_t n = 1;
  for (std::size_t k = 1; k < count.size(); ++k) n *= static_cast<std::size_t>(count[k]);
  GF_ASSERT(n == out_values);
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace mem_space(rank, count.data());
  ds.read(out, type, mem_space, file_space);
}

H5::DataSet open_resizable(H5::Group& g, const std::string& name, const H5::PredType& type) {
  if (g.nameExists(name)) return g.openDataSet(name);
  hsize_t zero = 0, maxd = H5S_UNLIMITED, chunk = 4096;
  H5::DataSpace space(1, &zero, &maxd);
  H5::DSetCreatPropList props;
  props.setChunk(1, &chunk);
  H5::DataSet ds = g.createDataSet(name, type, space, props);
  props.close();
  space.close();
  return ds;
}

void write_resizable(H5::DataSet& ds, const void* data, hsize_t n, const H5::PredType& type) {
  ds.extend(&n);
  if (n) ds.write(data, type);
}

void write_resizable(H5::Group& g, const std::string& name, const void* data, hsize_t n, const H5::PredType& type) {
  H5::DataSet ds = open_resizable(g, name, type);
  write_resizable(ds, data, n, type);
  ds.close();
}

void set_scalar_attribute(H5::H5Object& obj, const std::string& name, const H5::PredType& type, const void* value) {
  H5::Attribute a =
      obj.attrExists(name) ? obj.openAttribute(name) : obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
  a.close();
}

void set_unit(H5::DataSet& ds, const std::string& unit) { write_fixed_string_attribute(ds, "unit", unit); }

double finite_attribute(const H5::H5Object& obj, const std::string& name, const std::string& file) {
  const double v = read_double_attribute(obj, name);
  if (!std::isfinite(v))
    throw InputError("'" + file + "': attribute '" + obj.getObjName() + "/" + name + "' is " + std::to_string(v) +
                     ", not a finite number; the file is corrupt");
  return v;
}

void require_finite(const std::vector<double>& v, const std::string& file, const std::string& dataset) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InputError("'" + file + "': " + dataset + " holds a non-finite value at index " + std::to_string(i) +
                       "; the file is corrupt");
}

Element create_element(H5::Group& parent, const std::string& name, const std::vector<hsize_t>& row,
                       const std::string& unit) {
  H5::Group g = parent.createGroup(name);
  Element e{create_extendable(g, "step", H5::PredType::NATIVE_LLONG, {}),
            create_extendable(g, "time", H5::PredType::NATIVE_DOUBLE, {}),
            create_extendable(g, "value", H5::PredType::NATIVE_DOUBLE, row)};
  set_unit(e.time, "s");
  set_unit(e.value, unit);
  g.close();
  return e;
}

void close_element(Element& e) {
  e.step.close();
  e.time.close();
  e.value.close();
}

Element open_element(const H5::Group& parent, const std::string& name) {
  if (!parent.nameExists(name))
    throw InputError("group '" + parent.getObjName() + "/" + name + "' is missing in '" + parent.getFileName() +
                     "'; is this a grainflow sim.h5?");
  H5::Group g = parent.openGroup(name);
  for (const char* d : {"step", "time", "value"})
    if (!g.nameExists(d) || g.childObjType(d) != H5O_TYPE_DATASET)
      throw InputError("dataset '" + g.getObjName() + "/" + d + "' is missing in '" + g.getFileName() + "'");
  Element e{g.openDataSet("step"), g.openDataSet("time"), g.openDataSet("value")};
  const std::string base = "dataset '" + g.getObjName() + "/";
  check_numeric_dataset(e.step, base + "step'");
  check_numeric_dataset(e.time, base + "time'");
  check_numeric_dataset(e.value, base + "value'");
  for (const H5::DataSet* ds : {&e.step, &e.time})
    if (ds->getSpace().getSimpleExtentNdims() != 1)
      throw InputError(base + (ds == &e.step ? "step" : "time") + "' in '" + g.getFileName() + "' must be 1-D");
  g.close();
  return e;
}

std::vector<hsize_t> value_dims(const Element& e, const std::string& what, std::size_t rank) {
  H5::DataSpace vs = e.value.getSpace();
  const int nd = vs.getSimpleExtentNdims();
  if (nd != static_cast<int>(rank))
    throw InputError(what + " must be " + std::to_string(rank) + "-D, it is " + std::to_string(nd) + "-D");
  std::vector<hsize_t> dims(rank);
  vs.getSimpleExtentDims(dims.data());
  return dims;
}

}  // namespace grainflow::h5
