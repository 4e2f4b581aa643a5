// Small file helpers the core shares: whole-file writes that readers never see half done, links
// that fall back to copies, and the pieces the pipes to child processes need.
#pragma once

#include <cstdint>
#include <string>

namespace densereward {

// Writes `text` to `path` through `path`.tmp and a rename; with `durable`, fsyncs before the
// rename so the file survives a power cut too. Throws RunError naming the file.
void write_file_atomic(const std::string& path, const std::string& text, bool durable = false);

// Writes `size` bytes to `path` (truncating it) and flushes them to disk; RunError naming the file
// (a full disk among the reasons) with the partial file removed.
void write_bytes_durable(const std::string& path, const void* data, std::size_t size);

// Makes sure `bytes` can be written beside `path` before a writer that handles a full disk badly
// (libhdf5 1.10 crashes closing a file whose writes failed) starts: the room is taken by a file of
// that size beside it and given back at once. RunError naming `what` (and the disk) when there is none.
void reserve_room(const std::string& path, std::uintmax_t bytes, const std::string& what);

// Flushes a file's data to disk (fsync). Throws RunError naming the file.
void sync_file(const std::string& path);

// A hard link when both paths share a file system (instant, no space), a copy otherwise; an
// existing `to` is replaced. Throws RunError naming both.
void link_or_copy(const std::string& from, const std::string& to);

// Writes all of `text` to the descriptor (retrying short writes and EINTR); false on an error.
bool write_all(int fd, const std::string& text);

// A file the project ships (`relative` to the source tree's root: "configs/objects/library.yaml"):
// under share/densereward/ beside the installed core library, else in the source tree the core was
// built from; empty when neither has it.
std::string shipped_file(const std::string& relative);

// The SHA-256 of a file's bytes, in hex. Throws RunError naming the file when it cannot be read.
std::string sha256_file(const std::string& path);

// Resident memory (MB) of process `pid` (0: this one) now, from /proc; 0 when it is gone.
double resident_mb(int pid = 0);

// "SIGSEGV" for SIGSEGV, "signal N" for a number without a name.
std::string signal_name(int sig);

}  // namespace densereward
