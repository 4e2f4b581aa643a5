// Attributes of HDF5 objects, as the project's files write and read them: strings as
// variable-length UTF-8 (h5py gives them back as `str`, so `attrs['instruction'] == '...'` holds;
// an empty one is stored as " "), scalars of native types. Files written before 2026-12-21 hold
// fixed-length byte strings, which read_string_attr reads too. Shared by the dataset shards and
// the candidate-group files.
#pragma once

#include <H5Cpp.h>

#include <string>

namespace densereward::hdf5 {

void write_string_attr(H5::H5Object& obj, const std::string& name, const std::string& value);

template <class T>
void write_scalar_attr(H5::H5Object& obj, const std::string& name, const H5::PredType& type, T value) {
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, &value);
}

// The attribute's text; empty when the object has no attribute of that name.
std::string read_string_attr(const H5::H5Object& obj, const std::string& name);

}  // namespace densereward::hdf5
