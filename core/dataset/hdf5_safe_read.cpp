#include "core/dataset/hdf5_safe_read.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>

#include "core/common/errors.h"

namespace densereward {

std::string hdf5_failure(const H5::Exception& e) {
  // HDF5's own error stack holds the cause below the C++ API's "H5Fopen failed"; for a short file
  // its superblock check says "truncated file: eof = N, sblock->base_addr = 0, stored_eof = M".
  std::vector<std::string> lines;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        if (err->desc) static_cast<std::vector<std::string>*>(data)->push_back(err->desc);
        return 0;
      },
      &lines);
  for (const std::string& l : lines) {
    unsigned long long eof = 0, stored = 0, base = 0;
    if (std::sscanf(l.c_str(), "truncated file: eof = %llu, sblock->base_addr = %llu, stored_eof = %llu", &eof, &base,
                    &stored) == 3)
      return "truncated: " + std::to_string(eof) + " of " + std::to_string(stored) + " bytes";
  }
  const std::string top = e.getDetailMsg();
  return lines.empty() || lines.back() == top ? top : top + " (" + lines.back() + ")";
}

size_t checked_elements(const H5::DataSet& d, size_t element_size, const std::string& where) {
  const hssize_t n = d.getSpace().getSimpleExtentNpoints();
  const double claimed = static_cast<double>(n) * static_cast<double>(element_size);
  const hsize_t stored_bytes = d.getStorageSize();
  // A damaged layout message can claim any storage size (4 GB at an address past the end, found by
  // tests/fuzz/fuzz_hdf5_reader: the read then fails, but only after the buffer was allocated and
  // zeroed); no dataset of this project's files stores more than the file holds.
  hsize_t file_bytes = 0;
  const hid_t file = H5Iget_file_id(d.getId());
  const bool sized = file >= 0 && H5Fget_filesize(file, &file_bytes) >= 0;
  if (file >= 0) H5Fclose(file);
  if (sized && stored_bytes > file_bytes)
    throw RunError(where + " claims to store " + std::to_string(stored_bytes) + " bytes in a file of " +
                   std::to_string(file_bytes) + " (the file is damaged)");
  const double stored = static_cast<double>(stored_bytes);
  // More bytes than deflate's best ratio (1032:1) of what is stored cannot be true; a compact
  // dataset stores exactly what it claims.
  const bool compact = d.getCreatePlist().getLayout() == H5D_COMPACT;
  if (n < 0 || claimed > 1032.0 * stored + 1e6 || (compact && claimed != stored))
    throw RunError(where + " claims " + std::to_string(n) + " elements but stores " +
                   std::to_string(static_cast<long long>(stored)) + " bytes (the file is damaged)");
  return static_cast<size_t>(n);
}

std::vector<unsigned char> read_checked(const H5::DataSet& d, hid_t type, const std::string& where) {
  const size_t element = H5Tget_size(type);
  const size_t n = checked_elements(d, element, where);
  std::vector<unsigned char> out(n * element);
  if (n == 0) return out;
  const H5::DSetCreatPropList dcpl = d.getCreatePlist();
  if (dcpl.getLayout() != H5D_CHUNKED) {
    if (H5Dread(d.getId(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      throw RunError("cannot read " + where);
    return out;
  }
  const H5::DataSpace space = d.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank < 1 || rank > 8) throw RunError(where + " has rank " + std::to_string(rank));
  std::vector<hsize_t> dims(static_cast<size_t>(rank)), chunk(static_cast<size_t>(rank));
  space.getSimpleExtentDims(dims.data());
  unsigned flags = 0, config = 0;
  size_t nelmts = 0;
  char name[32];
  bool ours = dcpl.getChunk(rank, chunk.data()) == rank && chunk[0] == 1 && dcpl.getNfilters() == 1 &&
              dcpl.getFilter(0, flags, nelmts, nullptr, sizeof name, name, config) == H5Z_FILTER_DEFLATE;
  for (int k = 1; k < rank && ours; ++k) ours = chunk[static_cast<size_t>(k)] == dims[static_cast<size_t>(k)];
  if (!ours) throw RunError(where + " is not stored as deflated rows (the file is damaged or not ours)");
  // Each chunk is one row; its bytes are inflated here, and must come to exactly one row.
  const size_t row = out.size() / static_cast<size_t>(dims[0]);
  std::vector<unsigned char> packed;
  std::vector<hsize_t> offset(static_cast<size_t>(rank), 0);
  for (hsize_t t = 0; t < dims[0]; ++t) {
    offset[0] = t;
    hsize_t stored = 0;
    if (H5Dget_chunk_storage_size(d.getId(), offset.data(), &stored) < 0 || stored == 0)
      throw RunError(where + ": row " + std::to_string(t) + " is missing");
    if (stored > compressBound(static_cast<uLong>(row)) + 1024)
      throw RunError(where + ": row " + std::to_string(t) + " stores " + std::to_string(stored) + " bytes, more than a row can take");
    packed.resize(static_cast<size_t>(stored));
    std::uint32_t mask = 0;
    if (H5Dread_chunk(d.getId(), H5P_DEFAULT, offset.data(), &mask, packed.data()) < 0)
      throw RunError("cannot read " + where + ", row " + std::to_string(t));
    unsigned char* dst = out.data() + static_cast<size_t>(t) * row;
    if (mask & 1u) {  // the filter was skipped for this chunk: stored as it is
      if (packed.size() != row) throw RunError(where + ": row " + std::to_string(t) + " has the wrong size");
      std::copy(packed.begin(), packed.end(), dst);
      continue;
    }
    uLongf size = static_cast<uLongf>(row);
    if (uncompress(dst, &size, packed.data(), static_cast<uLong>(packed.size())) != Z_OK || size != row)
      throw RunError(where + ": row " + std::to_string(t) + " does not inflate to " + std::to_string(row) + " bytes");
  }
  // The chunks hold the stored type's bytes; the caller's type must be the same layout (native
  // types of the stored ones, which is all this project writes and reads).
  const hid_t stored_type = H5Dget_type(d.getId());
  const bool same = H5Tget_size(stored_type) == element && H5Tget_class(stored_type) == H5Tget_class(type) &&
                    (H5Tget_class(type) != H5T_INTEGER || H5Tget_order(stored_type) == H5Tget_order(type));
  H5Tclose(stored_type);
  if (!same) throw RunError(where + " is not stored in the type it is read as");
  return out;
}

}  // namespace densereward
