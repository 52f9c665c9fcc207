#pragma once
// A small RAII wrapper over the HDF5 C API. Every call's return code is checked:
// a failure throws Hdf5Error naming the file and the object.
#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace msnav::h5 {

class Hdf5Error : public std::runtime_error {
 public:
  explicit Hdf5Error(const std::string& what, int system_error = 0)
      : std::runtime_error(what), system_error_(system_error) {}
  // The errno the file driver met (ENOSPC on a full disk), or 0.
  int system_error() const { return system_error_; }

 private:
  int system_error_;
};

// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  void reset();
  hid_t release() {
    const hid_t id = id_;
    id_ = H5I_INVALID_HID;
    return id;
  }
  hid_t id() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

// Silences HDF5's own error stack printing for the process (errors become exceptions).
void quiet_errors();

// Called first in main: errors silenced, and no HDF5 shutdown at exit. An id left
// open after an error (a file whose close failed on a full disk) is closed again by
// HDF5 1.10's exit handler, which died of a segfault doing so; every file msnav opens
// is closed explicitly, so the handler has nothing useful left to do.
void start_library();

class File {
 public:
  // A new file, built in memory and written to `path` (created O_EXCL|O_NOFOLLOW, then
  // fsynced) by close(); an error writing it carries the errno (Hdf5Error::system_error).
  static File create(const std::string& path);
  static File open_read(const std::string& path);
  const std::string& path() const { return path_; }
  hid_t id() const { return handle_.id(); }
  void flush();
  void close();

 private:
  File(Handle h, std::string path, bool in_memory = false)
      : handle_(std::move(h)), path_(std::move(path)), in_memory_(in_memory) {}
  void write_image();
  Handle handle_;
  std::string path_;
  bool in_memory_ = false;
};

// Writing (groups are created with their parents).
Handle create_group(const File& f, const std::string& path);
bool exists(const File& f, const std::string& path);
void write_attr(const File& f, hid_t obj, const std::string& name, const std::string& value);
void write_attr(const File& f, hid_t obj, const std::string& name, std::int64_t value);
void write_attr(const File& f, hid_t obj, const std::string& name, std::uint64_t value);
void write_attr(const File& f, hid_t obj, const std::string& name, double value);
void write_attr(const File& f, hid_t obj, const std::string& name, const std::vector<std::string>& values);
void write_attr(const File& f, hid_t obj, const std::string& name, const std::vector<std::uint64_t>& values);
// A soft link at `path` (parents created) naming `target`; it may dangle until the target is written.
void create_soft_link(const File& f, const std::string& path, const std::string& target);
// Datasets: dims row-major; compressed (shuffle + deflate) when `compress`.
void write_floats(const File& f, const std::string& path, const std::vector<hsize_t>& dims, const float* data, bool compress);
void write_doubles(const File& f, const std::string& path, const std::vector<hsize_t>& dims, const double* data);
void write_int8(const File& f, const std::string& path, const std::vector<hsize_t>& dims, const std::int8_t* data);
void write_int32(const File& f, const std::string& path, const std::vector<hsize_t>& dims, const std::int32_t* data);

// Reading.
bool has_attr(const File& f, const std::string& obj, const std::string& name);
std::string read_string_attr(const File& f, const std::string& obj, const std::string& name);
std::int64_t read_int_attr(const File& f, const std::string& obj, const std::string& name);
double read_double_attr(const File& f, const std::string& obj, const std::string& name);
std::vector<std::uint64_t> read_uint64_list_attr(const File& f, const std::string& obj, const std::string& name);
// The target of the soft link at `path`, or "" when it is not a soft link.
std::string soft_link_target(const File& f, const std::string& path);
std::vector<hsize_t> dims(const File& f, const std::string& path);
std::vector<float> read_floats(const File& f, const std::string& path);
std::vector<double> read_doubles(const File& f, const std::string& path);
std::vector<std::int8_t> read_int8(const File& f, const std::string& path);
std::vector<std::int32_t> read_int32(const File& f, const std::string& path);
// Names of a group's members, in HDF5's name order.
std::vector<std::string> members(const File& f, const std::string& group);
// Reads every dataset at or below `object` in full (checksums checked on the way);
// throws Hdf5Error naming the first dataset that cannot be read.
void read_every_dataset(const File& f, const std::string& object);
// Copies an object (group with everything below it) between files.
void copy_object(const File& from, const std::string& src, const File& to, const std::string& dst);

// Every dataset of the file (reached by hard links), as absolute paths; a dataset's
// open handle; the member names of a compound dataset's type, in order.
std::vector<std::string> dataset_paths(const File& f);
Handle open_dataset(const File& f, const std::string& path);
std::vector<std::string> field_names(const File& f, const std::string& path);

std::string library_version();

}  // namespace msnav::h5
