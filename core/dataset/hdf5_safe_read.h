// Reading a dataset's bytes from a shard that may be damaged. HDF5 1.10 (Debian 12) trusts a
// file's sizes in places: a damaged dimension makes a reader allocate terabytes, a compact
// dataset shorter than its dataspace is over-read, a deflated chunk that inflates short is
// over-read, a layout that claims more storage than the file holds has its buffer made and zeroed
// before the read fails (all found by tests/fuzz/fuzz_hdf5_reader). These checks come first, so such a file
// gives a RunError naming it; the chunks the writer makes are inflated here with zlib.
#pragma once

#include <H5Cpp.h>

#include <cstddef>
#include <string>
#include <vector>

namespace densereward {

// The elements the dataset claims, refused when the claim cannot be true.
size_t checked_elements(const H5::DataSet& d, size_t element_size, const std::string& where);

// Why an HDF5 call failed, for a message: "truncated: 1024 of 52311 bytes" when the file is shorter
// than its superblock says (a copy or a write cut short), else the exception's text with the most
// specific line of HDF5's error stack. Call it in the handler, before any other HDF5 call.
std::string hdf5_failure(const H5::Exception& e);

// All of the dataset's elements in memory type `type` (a native type of the stored one's size).
// Chunked data must be what Hdf5ShardWriter writes: chunks of one row of the first dimension,
// deflate as the only filter. Throws RunError naming `where`.
std::vector<unsigned char> read_checked(const H5::DataSet& d, hid_t type, const std::string& where);

}  // namespace densereward
