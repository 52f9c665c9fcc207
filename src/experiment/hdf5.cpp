#include "experiment/hdf5.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace msnav::h5 {

namespace {

// The errno of the innermost file-driver error on HDF5's error stack ("errno = 28"), or 0.
int driver_errno() {
  int found = 0;
  auto visit = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    const char* at = e->desc ? std::strstr(e->desc, "errno = ") : nullptr;
    if (at) *static_cast<int*>(data) = std::atoi(at + 8);
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, visit, &found);
  return found;
}

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  const int error = driver_errno();
  throw Hdf5Error(file + ": HDF5 error: " + what + (error ? std::string(" (") + std::strerror(error) + ")" : ""), error);
}

hid_t check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return id;
}

void check(herr_t status, const File& f, const std::string& what) {
  if (status < 0) fail(f.path(), what);
}

Handle checked(hid_t id, herr_t (*close)(hid_t), const std::string& file, const std::string& what) {
  return Handle(check(id, file, what), close);
}

Handle link_creation_with_parents(const std::string& file) {
  Handle lcpl = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, file, "property list");
  if (H5Pset_create_intermediate_group(lcpl, 1) < 0) fail(file, "intermediate groups");
  return lcpl;
}

Handle vlen_string_type(const std::string& file) {
  Handle t = checked(H5Tcopy(H5T_C_S1), H5Tclose, file, "string type");
  if (H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0) fail(file, "string type");
  return t;
}

bool fletcher32_available() {
  unsigned config = 0;
  return H5Zfilter_avail(H5Z_FILTER_FLETCHER32) > 0 && H5Zget_filter_info(H5Z_FILTER_FLETCHER32, &config) >= 0 &&
         (config & H5Z_FILTER_CONFIG_ENCODE_ENABLED) && (config & H5Z_FILTER_CONFIG_DECODE_ENABLED);
}

void write_dataset(const File& f, const std::string& path, const std::vector<hsize_t>& dims, hid_t type,
                   const void* data, bool compress) {
  Handle space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, f.path(),
                         "dataspace for " + path);
  Handle dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, f.path(), "property list");
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (compress && total > 0) {
    // Chunks of whole trailing planes, about 64k elements.
    std::vector<hsize_t> chunk(dims);
    hsize_t size = total;
    for (std::size_t i = 0; i < chunk.size() && size > 65536; ++i) {
      const hsize_t per = size / chunk[i];
      chunk[i] = std::max<hsize_t>(1, 65536 / std::max<hsize_t>(1, per));
      size = per * chunk[i];
    }
    for (std::size_t i = 0; i < chunk.size(); ++i) chunk[i] = std::min(std::max<hsize_t>(chunk[i], 1), dims[i]);
    check(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), f, "chunking " + path);
    check(H5Pset_shuffle(dcpl), f, "shuffle " + path);
    check(H5Pset_deflate(dcpl, 4), f, "deflate " + path);
    // A checksum of every stored chunk: a damaged chunk is an error on reading, never
    // silently other numbers.
    if (!fletcher32_available()) fail(f.path(), "the Fletcher32 filter is not available in this HDF5 build");
    check(H5Pset_fletcher32(dcpl), f, "fletcher32 " + path);
  }
  Handle lcpl = link_creation_with_parents(f.path());
  Handle ds = checked(H5Dcreate2(f.id(), path.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT), H5Dclose, f.path(),
                      "creating dataset " + path);
  if (total > 0) check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), f, "writing " + path);
}

template <typename T>
std::vector<T> read_dataset(const File& f, const std::string& path, hid_t type) {
  Handle ds = checked(H5Dopen2(f.id(), path.c_str(), H5P_DEFAULT), H5Dclose, f.path(), "no dataset " + path);
  hsize_t total = 1;
  for (hsize_t d : dims(f, path)) total *= d;
  std::vector<T> out(total);
  if (total > 0) check(H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), f, "reading " + path);
  return out;
}

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::reset() {
  if (id_ >= 0 && close_) close_(id_);
  id_ = H5I_INVALID_HID;
}

void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void start_library() {
  H5dont_atexit();
  quiet_errors();
}

File File::create(const std::string& path) {
  quiet_errors();
  // In memory (the core driver, no backing store): HDF5 never writes to the disk itself.
  // After a failed write (ENOSPC) HDF5 1.10 goes on from a broken cache and crashes in
  // the next call (a segfault in H5Ocopy); a memory image cannot fail that way, and
  // close() writes it to `path` with plain, checked system calls.
  Handle fapl = checked(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, path, "property list");
  if (H5Pset_fapl_core(fapl, std::size_t{16} << 20, 0) < 0) fail(path, "in-memory file driver");
  return File(checked(H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl), H5Fclose, path, "cannot create the file"),
              path, true);
}

File File::open_read(const std::string& path) {
  quiet_errors();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Hdf5Error(path + ": not an HDF5 file (or unreadable)");
  return File(checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, path, "cannot open the file"), path);
}

void File::flush() { check(H5Fflush(id(), H5F_SCOPE_GLOBAL), *this, "flush"); }

void File::close() {
  if (handle_.id() < 0) return;
  if (in_memory_) write_image();
  // Closed explicitly to check the status: for a file opened from disk, this is where
  // buffered data reaches it.
  if (H5Fclose(handle_.release()) < 0) fail(path_, "closing the file");
}

void File::write_image() {
  check(H5Fflush(id(), H5F_SCOPE_GLOBAL), *this, "flush");
  const ssize_t size = H5Fget_file_image(id(), nullptr, 0);
  if (size < 0) fail(path_, "the file's image");
  std::vector<char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(id(), image.data(), image.size()) != size) fail(path_, "the file's image");
  // A new file only (never through a link, never over an existing file).
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw Hdf5Error(path_ + ": cannot create the file: " + std::strerror(errno), errno);
  std::size_t done = 0;
  while (done < image.size()) {
    const ssize_t n = ::write(fd, image.data() + done, image.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw Hdf5Error(path_ + ": cannot write the file: " + std::strerror(error), error);
    }
    done += static_cast<std::size_t>(n);
  }
  const int synced = ::fsync(fd);
  const int error = errno;
  if (::close(fd) != 0 || synced != 0) {
    const int e = synced != 0 ? error : errno;
    throw Hdf5Error(path_ + ": cannot write the file: " + std::strerror(e), e);
  }
}

Handle create_group(const File& f, const std::string& path) {
  Handle lcpl = link_creation_with_parents(f.path());
  return checked(H5Gcreate2(f.id(), path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, f.path(),
                 "creating group " + path);
}

bool exists(const File& f, const std::string& path) {
  // Walk the path: H5Lexists fails on a missing intermediate component.
  std::string prefix;
  std::size_t pos = 1;
  while (pos <= path.size()) {
    const std::size_t next = path.find('/', pos);
    prefix = path.substr(0, next);
    if (H5Lexists(f.id(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  return true;
}

void write_attr(const File& f, hid_t obj, const std::string& name, const std::string& value) {
  Handle type = vlen_string_type(f.path());
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, f.path(), "dataspace");
  Handle attr = checked(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, f.path(),
                        "attribute " + name);
  const char* ptr = value.c_str();
  check(H5Awrite(attr, type, &ptr), f, "attribute " + name);
}

void write_attr(const File& f, hid_t obj, const std::string& name, std::int64_t value) {
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, f.path(), "dataspace");
  Handle attr = checked(H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "attribute " + name);
  check(H5Awrite(attr, H5T_NATIVE_INT64, &value), f, "attribute " + name);
}

void write_attr(const File& f, hid_t obj, const std::string& name, std::uint64_t value) {
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, f.path(), "dataspace");
  Handle attr = checked(H5Acreate2(obj, name.c_str(), H5T_STD_U64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "attribute " + name);
  check(H5Awrite(attr, H5T_NATIVE_UINT64, &value), f, "attribute " + name);
}

void write_attr(const File& f, hid_t obj, const std::string& name, double value) {
  Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, f.path(), "dataspace");
  Handle attr = checked(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "attribute " + name);
  check(H5Awrite(attr, H5T_NATIVE_DOUBLE, &value), f, "attribute " + name);
}

void write_attr(const File& f, hid_t obj, const std::string& name, const std::vector<std::uint64_t>& values) {
  const hsize_t n = values.size();
  Handle space = checked(H5Screate_simple(1, &n, nullptr), H5Sclose, f.path(), "dataspace");
  Handle attr = checked(H5Acreate2(obj, name.c_str(), H5T_STD_U64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "attribute " + name);
  if (n > 0) check(H5Awrite(attr, H5T_NATIVE_UINT64, values.data()), f, "attribute " + name);
}

void create_soft_link(const File& f, const std::string& path, const std::string& target) {
  Handle lcpl = link_creation_with_parents(f.path());
  check(H5Lcreate_soft(target.c_str(), f.id(), path.c_str(), lcpl, H5P_DEFAULT), f, "link " + path);
}

void write_attr(const File& f, hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  Handle type = vlen_string_type(f.path());
  const hsize_t n = values.size();
  Handle space = checked(H5Screate_simple(1, &n, nullptr), H5Sclose, f.path(), "dataspace");
  Handle attr = checked(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, f.path(),
                        "attribute " + name);
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  if (n > 0) check(H5Awrite(attr, type, ptrs.data()), f, "attribute " + name);
}

void write_floats(const File& f, const std::string& path, const std::vector<hsize_t>& d, const float* data, bool compress) {
  write_dataset(f, path, d, H5T_NATIVE_FLOAT, data, compress);
}
void write_doubles(const File& f, const std::string& path, const std::vector<hsize_t>& d, const double* data) {
  write_dataset(f, path, d, H5T_NATIVE_DOUBLE, data, false);
}
void write_int8(const File& f, const std::string& path, const std::vector<hsize_t>& d, const std::int8_t* data) {
  write_dataset(f, path, d, H5T_NATIVE_INT8, data, true);
}
void write_int32(const File& f, const std::string& path, const std::vector<hsize_t>& d, const std::int32_t* data) {
  write_dataset(f, path, d, H5T_NATIVE_INT32, data, false);
}

bool has_attr(const File& f, const std::string& obj, const std::string& name) {
  return H5Aexists_by_name(f.id(), obj.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::string read_string_attr(const File& f, const std::string& obj, const std::string& name) {
  Handle attr = checked(H5Aopen_by_name(f.id(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "missing attribute " + name);
  Handle ftype = checked(H5Aget_type(attr), H5Tclose, f.path(), "attribute type");
  if (H5Tget_class(ftype) != H5T_STRING) fail(f.path(), "attribute " + name + " is not a string");
  if (H5Tis_variable_str(ftype) > 0) {
    Handle type = vlen_string_type(f.path());
    char* ptr = nullptr;
    check(H5Aread(attr, type, &ptr), f, "attribute " + name);
    std::string out = ptr ? ptr : "";
    H5free_memory(ptr);
    return out;
  }
  const std::size_t size = H5Tget_size(ftype);
  std::string out(size, '\0');
  check(H5Aread(attr, ftype, out.data()), f, "attribute " + name);
  return out.substr(0, out.find('\0'));
}

std::vector<std::uint64_t> read_uint64_list_attr(const File& f, const std::string& obj, const std::string& name) {
  Handle attr = checked(H5Aopen_by_name(f.id(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "missing attribute " + name);
  Handle space = checked(H5Aget_space(attr), H5Sclose, f.path(), "attribute " + name);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) fail(f.path(), "attribute " + name);
  std::vector<std::uint64_t> v(static_cast<std::size_t>(n));
  if (n > 0) check(H5Aread(attr, H5T_NATIVE_UINT64, v.data()), f, "attribute " + name);
  return v;
}

std::string soft_link_target(const File& f, const std::string& path) {
  H5L_info_t info;
  if (H5Lget_info(f.id(), path.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_SOFT) return "";
  std::string target(info.u.val_size, '\0');
  if (H5Lget_val(f.id(), path.c_str(), target.data(), target.size(), H5P_DEFAULT) < 0) fail(f.path(), "link " + path);
  target.resize(strnlen(target.data(), target.size()));
  return target;
}

std::int64_t read_int_attr(const File& f, const std::string& obj, const std::string& name) {
  Handle attr = checked(H5Aopen_by_name(f.id(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "missing attribute " + name);
  std::int64_t v = 0;
  check(H5Aread(attr, H5T_NATIVE_INT64, &v), f, "attribute " + name);
  return v;
}

double read_double_attr(const File& f, const std::string& obj, const std::string& name) {
  Handle attr = checked(H5Aopen_by_name(f.id(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                        f.path(), "missing attribute " + name);
  double v = 0;
  check(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), f, "attribute " + name);
  return v;
}

std::vector<hsize_t> dims(const File& f, const std::string& path) {
  Handle ds = checked(H5Dopen2(f.id(), path.c_str(), H5P_DEFAULT), H5Dclose, f.path(), "no dataset " + path);
  Handle space = checked(H5Dget_space(ds), H5Sclose, f.path(), "dataspace of " + path);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) fail(f.path(), "rank of " + path);
  std::vector<hsize_t> d(rank);
  if (rank > 0 && H5Sget_simple_extent_dims(space, d.data(), nullptr) < 0) fail(f.path(), "dims of " + path);
  return d;
}

std::vector<float> read_floats(const File& f, const std::string& path) { return read_dataset<float>(f, path, H5T_NATIVE_FLOAT); }
std::vector<double> read_doubles(const File& f, const std::string& path) { return read_dataset<double>(f, path, H5T_NATIVE_DOUBLE); }
std::vector<std::int8_t> read_int8(const File& f, const std::string& path) { return read_dataset<std::int8_t>(f, path, H5T_NATIVE_INT8); }
std::vector<std::int32_t> read_int32(const File& f, const std::string& path) {
  return read_dataset<std::int32_t>(f, path, H5T_NATIVE_INT32);
}

std::vector<std::string> members(const File& f, const std::string& group) {
  Handle g = checked(H5Gopen2(f.id(), group.c_str(), H5P_DEFAULT), H5Gclose, f.path(), "no group " + group);
  H5G_info_t info;
  check(H5Gget_info(g, &info), f, "group info " + group);
  std::vector<std::string> out;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t n = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (n < 0) fail(f.path(), "member names of " + group);
    std::string name(static_cast<std::size_t>(n) + 1, '\0');
    H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(n));
    out.push_back(name);
  }
  return out;
}

void read_every_dataset(const File& f, const std::string& object) {
  std::vector<std::string> paths;
  auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  Handle obj = checked(H5Oopen(f.id(), object.c_str(), H5P_DEFAULT), H5Oclose, f.path(), "cannot open " + object);
  check(H5Ovisit2(obj, H5_INDEX_NAME, H5_ITER_INC, visit, &paths, H5O_INFO_BASIC), f, "visiting " + object);
  for (const std::string& name : paths) {
    const std::string path = name == "." ? object : object + "/" + name;
    Handle ds = checked(H5Dopen2(obj, name.c_str(), H5P_DEFAULT), H5Dclose, f.path(), "cannot open " + path);
    Handle ftype = checked(H5Dget_type(ds), H5Tclose, f.path(), "type of " + path);
    // Read as stored (no conversion), so any type reads; variable-length data msnav never writes.
    if (H5Tdetect_class(ftype, H5T_VLEN) > 0 || H5Tis_variable_str(ftype) > 0) continue;
    const std::size_t size = H5Tget_size(ftype);
    Handle space = checked(H5Dget_space(ds), H5Sclose, f.path(), "dataspace of " + path);
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank < 0 || size == 0) fail(f.path(), "dataspace of " + path);
    std::vector<hsize_t> d(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
    if (rank == 0) {
      std::vector<char> buf(size);
      check(H5Dread(ds, ftype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), f, "reading " + path);
      continue;
    }
    // Slabs of whole rows, about 16 MiB each (a chunk's rows at least).
    hsize_t row = size;
    for (int i = 1; i < rank; ++i) row *= d[i];
    const hsize_t rows = std::max<hsize_t>(1, (hsize_t{16} << 20) / std::max<hsize_t>(row, 1));
    std::vector<char> buf(static_cast<std::size_t>(std::min(rows, d[0]) * row));
    for (hsize_t first = 0; first < d[0]; first += rows) {
      std::vector<hsize_t> start(d.size(), 0), count(d);
      start[0] = first;
      count[0] = std::min(rows, d[0] - first);
      Handle memory = checked(H5Screate_simple(rank, count.data(), nullptr), H5Sclose, f.path(), "dataspace");
      check(H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), f,
            "selecting rows of " + path);
      check(H5Dread(ds, ftype, memory, space, H5P_DEFAULT, buf.data()), f, "reading " + path);
    }
  }
}

void copy_object(const File& from, const std::string& src, const File& to, const std::string& dst) {
  Handle lcpl = link_creation_with_parents(to.path());
  if (H5Ocopy(from.id(), src.c_str(), to.id(), dst.c_str(), H5P_DEFAULT, lcpl) < 0)
    fail(to.path(), "copying " + src + " from " + from.path());
}

std::vector<std::string> dataset_paths(const File& f) {
  std::vector<std::string> out;
  auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
    return 0;
  };
  check(H5Ovisit2(f.id(), H5_INDEX_NAME, H5_ITER_INC, visit, &out, H5O_INFO_BASIC), f, "visiting the file's objects");
  return out;
}

Handle open_dataset(const File& f, const std::string& path) {
  return checked(H5Dopen2(f.id(), path.c_str(), H5P_DEFAULT), H5Dclose, f.path(), "no dataset " + path);
}

std::vector<std::string> field_names(const File& f, const std::string& path) {
  Handle ds = open_dataset(f, path);
  Handle type = checked(H5Dget_type(ds), H5Tclose, f.path(), "type of " + path);
  std::vector<std::string> out;
  if (H5Tget_class(type) != H5T_COMPOUND) return out;
  const int n = H5Tget_nmembers(type);
  for (int i = 0; i < n; ++i) {
    char* name = H5Tget_member_name(type, static_cast<unsigned>(i));
    if (!name) fail(f.path(), "field names of " + path);
    out.emplace_back(name);
    H5free_memory(name);
  }
  return out;
}

std::string library_version() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
}

}  // namespace msnav::h5
