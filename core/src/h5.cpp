// SPDX-License-Identifier: MIT
#include "grainflow/core/h5.hpp"

#include "grainflow/core/errors.hpp"

namespace grainflow::h5 {

void silence_errors() { H5::Exception::dontPrint(); }

H5::H5File open_read(const std::filesystem::path& path) {
  silence_errors();
  if (!std::filesystem::exists(path)) throw InputError("file '" + path.string() + "' does not exist");
  try {
    if (!H5::H5File::isHdf5(path.string()))
      throw InputError("file '" + path.string() + "' is not an HDF5 file");
    return H5::H5File(path.string(), H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw InputError("cannot open HDF5 file '" + path.string() + "': " + e.getDetailMsg());
  }
}

namespace {
template <class T>
void write_impl(H5::Group& group, const std::string& name, const std::vector<T>& data, const H5::PredType& type) {
  hsize_t dims[1] = {data.size()};
  H5::DataSpace space(1, dims);
  H5::DSetCreatPropList props;
  if (data.size() > 4096) {
    hsize_t chunk[1] = {std::min<hsize_t>(data.size(), 65536)};
    props.setChunk(1, chunk);
    props.setDeflate(1);
  }
  H5::DataSet ds = group.createDataSet(name, type, space, props);
  if (!data.empty()) ds.write(data.data(), type);
}

template <class T>
std::vector<T> read_impl(const H5::Group& group, const std::string& name, const H5::PredType& type) {
  if (!group.nameExists(name))
    throw InputError("dataset '" + group.getObjName() + "/" + name + "' is missing in '" + group.getFileName() + "'");
  H5::DataSet ds = group.openDataSet(name);
  H5::DataSpace space = ds.getSpace();
  if (space.getSimpleExtentNdims() != 1)
    throw InputError("dataset '" + group.getObjName() + "/" + name + "' in '" + group.getFileName() + "' must be 1-D");
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  std::vector<T> out(n);
  if (n) ds.read(out.data(), type);
  return out;
}
}  // namespace

void write_vector(H5::Group& g, const std::string& n, const std::vector<double>& d) { write_impl(g, n, d, H5::PredType::NATIVE_DOUBLE); }
void write_vector(H5::Group& g, const std::string& n, const std::vector<float>& d) { write_impl(g, n, d, H5::PredType::NATIVE_FLOAT); }
void write_vector(H5::Group& g, const std::string& n, const std::vector<long long>& d) { write_impl(g, n, d, H5::PredType::NATIVE_LLONG); }
void write_vector(H5::Group& g, const std::string& n, const std::vector<int>& d) { write_impl(g, n, d, H5::PredType::NATIVE_INT); }

std::vector<double> read_vector_double(const H5::Group& g, const std::string& n) { return read_impl<double>(g, n, H5::PredType::NATIVE_DOUBLE); }
std::vector<long long> read_vector_int64(const H5::Group& g, const std::string& n) { return read_impl<long long>(g, n, H5::PredType::NATIVE_LLONG); }

void write_string_attribute(H5::H5Object& object, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::DataSpace scalar(H5S_SCALAR);
  H5::Attribute attr = object.createAttribute(name, type, scalar);
  attr.write(type, value);
}

void write_double_attribute(H5::H5Object& object, const std::string& name, double value) {
  H5::DataSpace scalar(H5S_SCALAR);
  H5::Attribute attr = object.createAttribute(name, H5::PredType::NATIVE_DOUBLE, scalar);
  attr.write(H5::PredType::NATIVE_DOUBLE, &value);
}

bool has_attribute(const H5::H5Object& object, const std::string& name) { return object.attrExists(name); }

std::string read_string_attribute(const H5::H5Object& object, const std::string& name) {
  if (!object.attrExists(name))
    throw InputError("attribute '" + name + "' is missing on '" + object.getObjName() + "' in '" + object.getFileName() + "'");
  H5::Attribute attr = object.openAttribute(name);
  std::string value;
  attr.read(attr.getStrType(), value);
  return value;
}

double read_double_attribute(const H5::H5Object& object, const std::string& name) {
  if (!object.attrExists(name))
    throw InputError("attribute '" + name + "' is missing on '" + object.getObjName() + "' in '" + object.getFileName() + "'");
  H5::Attribute attr = object.openAttribute(name);
  double v = 0;
  attr.read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}

}  // namespace grainflow::h5
