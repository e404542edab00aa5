// SPDX-License-Identifier: MIT
#pragma once
// The HDF5 element helpers of sim.h5, shared by its reader (core/src/sim_reader.cpp) and its writer
// (nscd/src/sim_file.cpp): H5MD time-dependent elements {step, time, value}, extendable row series, and the
// small attribute forms H5MD prescribes. Internal: only modules that read or write HDF5 include it (target
// grainflow_core_h5), never a public header.
#include <H5Cpp.h>

#include <cstddef>
#include <string>
#include <vector>

#include "grainflow/core/internal/h5.hpp"

namespace grainflow::h5 {

/// "function: detail" of an HDF5 exception, for the InputError that wraps it.
std::string describe(const H5::Exception& e);

/// Extendable dataset of rows of shape `row` (frames × row...), chunked one row per chunk (1-D series: 1024
/// values per chunk, since a chunk per number would be mostly overhead).
H5::DataSet create_extendable(H5::Group& group, const std::string& name, const H5::PredType& type,
                              const std::vector<hsize_t>& row);
/// Append `rows` rows (contiguous in `data`, of the dataset's row shape) to an extendable dataset.
void append_rows(H5::DataSet& ds, const void* data, const H5::PredType& type, hsize_t rows);
/// Length of the first dimension (0 for a scalar dataset).
hsize_t rows_of(const H5::DataSet& ds);
/// Shrink the first dimension to `rows` if it is longer.
void truncate_rows(H5::DataSet ds, hsize_t rows);
/// Values per row of a (frames × ...) dataset: the product of its dimensions after the first.
std::size_t row_values(const H5::DataSet& ds);
/// Read row `index` of a (frames × ...) dataset into `out` (resized to the row's size), converting to `type`.
void read_row(const H5::DataSet& ds, hsize_t index, const H5::PredType& type, void* out, std::size_t out_values);
template <class T>
void read_row(const H5::DataSet& ds, hsize_t index, const H5::PredType& type, std::vector<T>& out) {
  out.resize(row_values(ds));
  read_row(ds, index, type, out.data(), out.size());
}

/// A 1-D dataset overwritten in place every frame (resized to the data, created on first use).
void write_resizable(H5::Group& group, const std::string& name, const void* data, hsize_t n, const H5::PredType& type);
/// The same on a dataset kept open (open_resizable): its data stay in the chunk cache until the file is flushed,
/// where closing a dataset would write them at once, ahead of the attributes that describe them.
H5::DataSet open_resizable(H5::Group& group, const std::string& name, const H5::PredType& type);
void write_resizable(H5::DataSet& ds, const void* data, hsize_t n, const H5::PredType& type);
template <class T>
void write_resizable(H5::Group& group, const std::string& name, const std::vector<T>& data, const H5::PredType& type) {
  write_resizable(group, name, data.data(), data.size(), type);
}

/// Integer array attribute (H5MD's `version`).
inline void write_int_array_attribute(H5::H5Object& object, const std::string& name, const std::vector<int>& values) {
  write_numeric_attribute(object, name, H5::PredType::NATIVE_INT, values.data(), values.size(), false);
}
/// Scalar integer attribute (H5MD's box `dimension`).
inline void write_scalar_int_attribute(H5::H5Object& object, const std::string& name, int value) {
  write_numeric_attribute(object, name, H5::PredType::NATIVE_INT, &value, 1, true);
}
/// Scalar numeric attribute that may already exist: rewritten in place, so that the file does not grow per frame.
void set_scalar_attribute(H5::H5Object& object, const std::string& name, const H5::PredType& type, const void* value);
/// H5MD units module: the fixed-length string attribute `unit` (e.g. "mm s-1") of a dataset.
void set_unit(H5::DataSet& ds, const std::string& unit);

/// A finite number from the scalar numeric attribute `name` of `object`; InputError naming `file` otherwise.
double finite_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);
/// All of `values` finite, else InputError naming `file`, `dataset` and the index.
void require_finite(const std::vector<double>& values, const std::string& file, const std::string& dataset);

/// The time-dependent H5MD element `name` under a group: {step, time, value}.
struct Element {
  H5::DataSet step, time, value;
};

/// A new element whose value is in `unit` and whose time is in seconds (H5MD units module); `row` is the shape
/// of one frame's value.
Element create_element(H5::Group& parent, const std::string& name, const std::vector<hsize_t>& row,
                       const std::string& unit);
/// An existing element, its three datasets checked numeric and step/time 1-D; InputError naming what is missing.
Element open_element(const H5::Group& parent, const std::string& name);
void close_element(Element& element);
/// Dimensions of an element's value dataset; InputError (`what` ...) unless it has rank `rank`.
std::vector<hsize_t> value_dims(const Element& element, const std::string& what, std::size_t rank);

}  // namespace grainflow::h5
