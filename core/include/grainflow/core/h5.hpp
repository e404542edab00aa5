// SPDX-License-Identifier: MIT
#pragma once
// Small helpers over the HDF5 C++ API for the datasets and attributes of grainflow's files.
#include <H5Cpp.h>

#include <filesystem>
#include <string>
#include <vector>

namespace grainflow::h5 {

/// Open an HDF5 file for reading; throws InputError naming the file if it is missing or not HDF5.
H5::H5File open_read(const std::filesystem::path& path);

/// Write a 1-D dataset (chunked and deflate-compressed when large).
void write_vector(H5::Group& group, const std::string& name, const std::vector<double>& data);
void write_vector(H5::Group& group, const std::string& name, const std::vector<float>& data);
void write_vector(H5::Group& group, const std::string& name, const std::vector<long long>& data);
void write_vector(H5::Group& group, const std::string& name, const std::vector<int>& data);

/// Read a 1-D dataset, converting to the requested type; throws InputError naming file and dataset.
std::vector<double> read_vector_double(const H5::Group& group, const std::string& name);
std::vector<long long> read_vector_int64(const H5::Group& group, const std::string& name);

/// Variable-length UTF-8 string attribute (the form MDAnalysis and h5py read).
void write_string_attribute(H5::H5Object& object, const std::string& name, const std::string& value);
void write_double_attribute(H5::H5Object& object, const std::string& name, double value);
std::string read_string_attribute(const H5::H5Object& object, const std::string& name);
double read_double_attribute(const H5::H5Object& object, const std::string& name);
bool has_attribute(const H5::H5Object& object, const std::string& name);

/// Turns HDF5's automatic error printing off (errors surface as exceptions with our messages).
void silence_errors();

}  // namespace grainflow::h5
