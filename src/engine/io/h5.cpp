#include "h5.h"

#include <algorithm>
#include <cstdio>

namespace soil_dem::io::h5 {

Id& Id::operator=(Id&& o) noexcept {
  if (this != &o) {
    close();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

herr_t Id::close() {
  herr_t r = 0;
  if (id_ >= 0 && closer_) r = closer_(id_);
  id_ = H5I_INVALID_HID;
  return r;
}

void silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

namespace {
herr_t innermost(unsigned n, const H5E_error2_t* err, void* data) {
  if (n == 0 && err && err->desc) *static_cast<std::string*>(data) = err->desc;
  return 0;
}
}  // namespace

std::string last_error() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, innermost, &desc);
  H5Eclear2(H5E_DEFAULT);
  return desc;
}

void File::fail(const std::string& what) const { throw Error(path_ + ": " + what); }

std::string File::missing(const std::string& what, bool complete) const {
  return (kind_.empty() ? "" : (complete ? "not a complete " : "not a ") + kind_ + ": ") + what + " is missing";
}

hid_t File::check(hid_t id, const std::string& call, const std::string& object) const {
  if (id < 0) ok(-1, call, object);
  return id;
}

void File::ok(herr_t r, const std::string& call, const std::string& object) const {
  if (r >= 0) return;
  const std::string desc = last_error();
  fail("HDF5 " + call + (object.empty() ? "" : " '" + object + "'") + " failed" +
       (desc.empty() ? "" : ": " + desc));
}

Id File::access_properties(Caches caches) const {
  Id fapl(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
  if (caches == Caches::streaming) {
    H5AC_cache_config_t mdc;
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    ok(H5Pget_mdc_config(fapl, &mdc), "H5Pget_mdc_config");
    mdc.set_initial_size = true;
    mdc.initial_size = 1 << 20;
    mdc.min_size = 1 << 20;
    mdc.max_size = 4 << 20;
    ok(H5Pset_mdc_config(fapl, &mdc), "H5Pset_mdc_config");
    ok(H5set_free_list_limits(1 << 20, 1 << 18, 1 << 20, 1 << 18, 1 << 20, 1 << 18), "H5set_free_list_limits");
    // Each dataset's chunk cache (1 MiB by default) keeps written chunks until it is full, and a
    // log's series are dozens of columns appended a row at a time: 1 MiB each, filled over hours
    // of rows, was the node's slow RSS growth (heaptrack: H5Dwrite from Column::append). An
    // appended column needs only the chunk it is writing; larger chunks (the frames') are
    // written whole and bypass the cache. w0 = 1: written chunks go first.
    ok(H5Pset_cache(fapl, 0, 101, 64 << 10, 1.0), "H5Pset_cache");
  }
  return fapl;
}

Id File::create(Caches caches) const {
  Id fcpl(check(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate"), H5Pclose);
  ok(H5Pset_obj_track_times(fcpl, false), "H5Pset_obj_track_times");
  Id fapl = access_properties(caches);
  const hid_t f = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  if (f < 0) {
    last_error();
    fail("cannot create the file (does its folder exist and is it writable?)");
  }
  return Id(f, H5Fclose);
}

Id File::open_read() const {
  const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) {
    last_error();
    fail("cannot open the file as HDF5 (missing, unreadable or not an HDF5 file)");
  }
  return Id(f, H5Fclose);
}

Id File::open_write(Caches caches) const {
  std::FILE* probe = std::fopen(path_.c_str(), "rb");
  if (!probe) return create(caches);
  std::fclose(probe);
  Id fapl = access_properties(caches);
  const hid_t f = H5Fopen(path_.c_str(), H5F_ACC_RDWR, fapl);
  if (f < 0) {
    last_error();
    fail("cannot open the file for writing as HDF5 (not an HDF5 file, or open elsewhere)");
  }
  return Id(f, H5Fclose);
}

Id File::create_group(hid_t parent, const std::string& name) const {
  Id lcpl(check(H5Pcreate(H5P_LINK_CREATE), "H5Pcreate", name), H5Pclose);
  ok(H5Pset_create_intermediate_group(lcpl, 1), "H5Pset_create_intermediate_group", name);
  Id gcpl(check(H5Pcreate(H5P_GROUP_CREATE), "H5Pcreate", name), H5Pclose);
  ok(H5Pset_obj_track_times(gcpl, false), "H5Pset_obj_track_times", name);
  return Id(check(H5Gcreate2(parent, name.c_str(), lcpl, gcpl, H5P_DEFAULT), "H5Gcreate2", name), H5Gclose);
}

Id File::open_group(hid_t parent, const std::string& name) const {
  return Id(check(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), "H5Gopen2", name), H5Gclose);
}

bool File::exists(hid_t parent, const std::string& name) const {
  return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0;
}

void File::attr(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                hsize_t n) const {
  if (H5Aexists(loc, name.c_str()) > 0) ok(H5Adelete(loc, name.c_str()), "H5Adelete", name);
  Id space(check(n ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_SCALAR), "H5Screate", name), H5Sclose);
  Id a(check(H5Acreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), "H5Acreate2", name),
       H5Aclose);
  ok(H5Awrite(a, mem_type, data), "H5Awrite", name);
  ok(a.close(), "H5Aclose", name);
}

void File::attr(hid_t loc, const std::string& name, double v) const {
  attr(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

void File::attr(hid_t loc, const std::string& name, long long v) const {
  attr(loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &v);
}

Id File::string_type() const {
  Id t(check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  ok(H5Tset_size(t, H5T_VARIABLE), "H5Tset_size");
  ok(H5Tset_cset(t, H5T_CSET_UTF8), "H5Tset_cset");
  return t;
}

Id File::counter(hid_t loc, const std::string& name, long long initial) const {
  if (H5Aexists(loc, name.c_str()) > 0) ok(H5Adelete(loc, name.c_str()), "H5Adelete", name);
  Id space(check(H5Screate(H5S_SCALAR), "H5Screate", name), H5Sclose);
  Id a(check(H5Acreate2(loc, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), "H5Acreate2", name),
       H5Aclose);
  set_counter(a, initial, name);
  return a;
}

void File::set_counter(hid_t counter, long long value, const std::string& name) const {
  ok(H5Awrite(counter, H5T_NATIVE_LLONG, &value), "H5Awrite", name);
}

void File::attr(hid_t loc, const std::string& name, const std::string& v) const {
  Id t = string_type();
  const char* p = v.c_str();
  attr(loc, name, t, t, &p);
}

void File::attr(hid_t loc, const std::string& name, const std::vector<double>& v) const {
  // An empty list is a one-dimensional space of zero extent, with nothing to write.
  const hsize_t n = v.size();
  if (H5Aexists(loc, name.c_str()) > 0) ok(H5Adelete(loc, name.c_str()), "H5Adelete", name);
  Id space(check(H5Screate_simple(1, &n, nullptr), "H5Screate", name), H5Sclose);
  Id a(check(H5Acreate2(loc, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), "H5Acreate2", name),
       H5Aclose);
  if (n > 0) ok(H5Awrite(a, H5T_NATIVE_DOUBLE, v.data()), "H5Awrite", name);
}

void File::attr(hid_t loc, const std::string& name, const std::vector<std::string>& v) const {
  Id t = string_type();
  std::vector<const char*> p;
  for (const auto& s : v) p.push_back(s.c_str());
  const hsize_t n = v.size();
  if (H5Aexists(loc, name.c_str()) > 0) ok(H5Adelete(loc, name.c_str()), "H5Adelete", name);
  Id space(check(H5Screate_simple(1, &n, nullptr), "H5Screate", name), H5Sclose);
  Id a(check(H5Acreate2(loc, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT), "H5Acreate2", name), H5Aclose);
  if (n > 0) ok(H5Awrite(a, t, p.data()), "H5Awrite", name);
}

void File::dataset(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, hsize_t rows,
                   hsize_t cols, const void* data, const std::string& units, const Layout& layout) const {
  const int rank = cols ? 2 : 1;
  const hsize_t dims[2] = {rows, cols};
  const hsize_t maxdims[2] = {layout.extendable ? H5S_UNLIMITED : rows, cols};
  Id space(check(H5Screate_simple(rank, dims, maxdims), "H5Screate_simple", name), H5Sclose);
  Id dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate", name), H5Pclose);
  ok(H5Pset_obj_track_times(dcpl, false), "H5Pset_obj_track_times", name);
  const hsize_t chunk_rows = layout.chunk_rows ? layout.chunk_rows : layout.extendable ? 256 : 0;
  if (chunk_rows) {
    const hsize_t chunk[2] = {std::max<hsize_t>(1, std::min<hsize_t>(std::max<hsize_t>(rows, 1), chunk_rows)),
                              std::max<hsize_t>(1, cols)};
    ok(H5Pset_chunk(dcpl, rank, chunk), "H5Pset_chunk", name);
    if (layout.compression > 0) {
      ok(H5Pset_shuffle(dcpl), "H5Pset_shuffle", name);
      ok(H5Pset_deflate(dcpl, static_cast<unsigned>(layout.compression)), "H5Pset_deflate", name);
    }
  }
  Id ds(check(H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "H5Dcreate2", name),
        H5Dclose);
  if (rows > 0) ok(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite", name);
  if (!units.empty()) attr(ds, "units", units);
  ok(ds.close(), "H5Dclose", name);
}

void File::doubles(hid_t loc, const std::string& name, const std::vector<double>& v, hsize_t cols,
                   const std::string& units, const Layout& layout) const {
  dataset(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, cols ? v.size() / cols : v.size(), cols, v.data(), units,
          layout);
}

void File::vec3s(hid_t loc, const std::string& name, const std::vector<Vec3>& v, const std::string& units,
                 const Layout& layout) const {
  std::vector<double> flat;
  flat.reserve(3 * v.size());
  for (const Vec3& x : v) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  dataset(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.size(), 3, flat.data(), units, layout);
}

hsize_t File::rows(hid_t loc, const std::string& name, hsize_t cols) const {
  if (!exists(loc, name)) fail(missing("dataset '" + name + "'", true));
  Id ds(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "H5Dopen2", name), H5Dclose);
  Id space(check(H5Dget_space(ds), "H5Dget_space", name), H5Sclose);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 1 || rank > 2) fail("dataset '" + name + "' has the wrong shape");
  H5Sget_simple_extent_dims(space, dims, nullptr);
  if (rank != (cols ? 2 : 1) || (cols && dims[1] != cols)) fail("dataset '" + name + "' has the wrong shape");
  return dims[0];
}

void File::read(hid_t loc, const std::string& name, hid_t mem_type, void* data) const {
  Id ds(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "H5Dopen2", name), H5Dclose);
  ok(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dread", name);
}

std::vector<double> File::read_doubles(hid_t loc, const std::string& name, hsize_t cols) const {
  const hsize_t n = rows(loc, name, cols);
  std::vector<double> v(n * (cols ? cols : 1));
  if (n) read(loc, name, H5T_NATIVE_DOUBLE, v.data());
  return v;
}

std::vector<Vec3> File::read_vec3s(hid_t loc, const std::string& name) const {
  const auto flat = read_doubles(loc, name, 3);
  std::vector<Vec3> v(flat.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return v;
}

bool File::has_attr(hid_t loc, const std::string& name) const { return H5Aexists(loc, name.c_str()) > 0; }

void File::read_attr(hid_t loc, const std::string& name, hid_t mem_type, void* data) const {
  if (!has_attr(loc, name)) fail(missing("attribute '" + name + "'", false));
  Id a(check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "H5Aopen", name), H5Aclose);
  ok(H5Aread(a, mem_type, data), "H5Aread", name);
}

std::string File::read_string(hid_t loc, const std::string& name) const {
  Id t = string_type();
  char* p = nullptr;
  read_attr(loc, name, t, &p);
  std::string s = p ? p : "";
  if (p) H5free_memory(p);
  return s;
}

std::vector<std::string> File::read_strings(hid_t loc, const std::string& name) const {
  if (!has_attr(loc, name)) fail(missing("attribute '" + name + "'", false));
  Id a(check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "H5Aopen", name), H5Aclose);
  Id space(check(H5Aget_space(a), "H5Aget_space", name), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n <= 0) return {};
  Id t = string_type();
  std::vector<char*> p(static_cast<std::size_t>(n), nullptr);
  ok(H5Aread(a, t, p.data()), "H5Aread", name);
  std::vector<std::string> out;
  for (char* s : p) {
    out.emplace_back(s ? s : "");
    if (s) H5free_memory(s);
  }
  return out;
}

Column::Column(const File& file, hid_t group, const std::string& name, hsize_t cols, const std::string& units,
               bool integer, hsize_t chunk_rows)
    : file_(&file), name_(name), cols_(cols), mem_type_(integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE) {
  const int rank = cols > 0 ? 2 : 1;
  const hsize_t dims[2] = {0, cols}, maxdims[2] = {H5S_UNLIMITED, cols}, chunk[2] = {chunk_rows, std::max<hsize_t>(cols, 1)};
  Id space(file.check(H5Screate_simple(rank, dims, maxdims), "H5Screate_simple", name), H5Sclose);
  Id dcpl(file.check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate", name), H5Pclose);
  file.ok(H5Pset_chunk(dcpl, rank, chunk), "H5Pset_chunk", name);
  file.ok(H5Pset_obj_track_times(dcpl, false), "H5Pset_obj_track_times", name);
  dataset_ = Id(file.check(H5Dcreate2(group, name.c_str(), integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, space,
                                      H5P_DEFAULT, dcpl, H5P_DEFAULT),
                           "H5Dcreate2", name),
                H5Dclose);
  if (!units.empty()) file.attr(dataset_, "units", units);
}

Column::Column(const File& file, hid_t group, const std::string& name, hsize_t cols, hsize_t rows, bool integer)
    : file_(&file), name_(name), cols_(cols), mem_type_(integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE) {
  const hsize_t have = file.rows(group, name, cols);
  if (have < rows)
    file.fail("cannot resume '" + name + "': the checkpoint has " + std::to_string(rows) + " rows, the file " +
              std::to_string(have));
  dataset_ = Id(file.check(H5Dopen2(group, name.c_str(), H5P_DEFAULT), "H5Dopen2", name), H5Dclose);
  const hsize_t dims[2] = {rows, cols};
  file.ok(H5Dset_extent(dataset_, dims), "H5Dset_extent", name);
  rows_ = rows;
}

void Column::append(const void* row) {
  const hsize_t dims[2] = {rows_ + 1, cols_};
  file_->ok(H5Dset_extent(dataset_, dims), "H5Dset_extent", name_);
  Id fspace(file_->check(H5Dget_space(dataset_), "H5Dget_space", name_), H5Sclose);
  const hsize_t start[2] = {rows_, 0}, count[2] = {1, cols_};
  file_->ok(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr), "H5Sselect_hyperslab",
            name_);
  const hsize_t mdims[1] = {cols_ > 0 ? cols_ : 1};
  Id mspace(file_->check(H5Screate_simple(1, mdims, nullptr), "H5Screate_simple", name_), H5Sclose);
  file_->ok(H5Dwrite(dataset_, mem_type_, mspace, fspace, H5P_DEFAULT, row), "H5Dwrite", name_);
  ++rows_;
}

}  // namespace soil_dem::io::h5
