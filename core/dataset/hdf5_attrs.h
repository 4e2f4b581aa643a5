// Attributes of HDF5 objects, as the project's files write and read them: strings as fixed-length
// C strings (an empty one stored as " ", which robomimic's readers accept), scalars of native
// types. Shared by the dataset shards and the candidate-group files.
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
