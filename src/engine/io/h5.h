// The engine's one HDF5 layer (internal to src/engine): owned identifiers, errors that name the
// file, attributes, whole datasets, growing time-series columns and the readers of beds and
// tests. Every file the engine writes (beds, frames, surfaces, tool series, the node's dig log)
// goes through it, so they share one set of conventions: strings are variable-length UTF-8,
// objects carry no time stamps (the same content gives the same bytes), every dataset with a
// physical quantity has a `units` attribute.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "soil_dem/core/types.h"

namespace soil_dem::io::h5 {

// One HDF5 identifier, closed with its H5?close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Id() { close(); }
  Id(Id&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept;
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and returns HDF5's result (the destructor ignores it).
  herr_t close();

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Switches HDF5's automatic error printing off: its errors become soil_dem::Error.
void silence();
// The innermost description on HDF5's error stack (then cleared); "" when there is none.
std::string last_error();

// Dataset storage: contiguous by default; chunked along rows (required for extendable ones),
// with shuffle + deflate at `compression` 1-9.
struct Layout {
  hsize_t chunk_rows = 0;   // 0: contiguous
  int compression = 0;      // 0: none
  bool extendable = false;  // maximum rows unlimited
};

// How much HDF5 may cache for a file. `streaming`: for a file written object after object and
// never read back (frames of a long run). By default HDF5's metadata cache adapts up to 32 MiB and
// its free lists keep up to 16 MiB of freed blocks, which a long run writing frames fills over
// its first few hundred frames; streaming holds the cache to 1-4 MiB and the free lists (process
// wide) to 1 MiB.
enum class Caches { library_default, streaming };

// HDF5 calls on one file: a failure throws soil_dem::Error "<path>: HDF5 <call> '<object>'
// failed: <HDF5's description>".
class File {
 public:
  // `kind` ("bed file") words the messages about missing objects: "not a complete bed file: ...".
  explicit File(std::string path, std::string kind = {}) : path_(std::move(path)), kind_(std::move(kind)) {
    silence();
  }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& what) const;
  hid_t check(hid_t id, const std::string& call, const std::string& object = {}) const;
  void ok(herr_t r, const std::string& call, const std::string& object = {}) const;

  // Creates (truncates) the file / opens it for reading.
  Id create(Caches caches = Caches::library_default) const;
  Id open_read() const;
  // Opens for writing, creating the file when it does not exist.
  Id open_write(Caches caches = Caches::library_default) const;
  // A group; `name` may be a path whose missing parents are made too.
  Id create_group(hid_t parent, const std::string& name) const;
  Id open_group(hid_t parent, const std::string& name) const;
  bool exists(hid_t parent, const std::string& name) const;

  // ---- attributes (created, or replaced when present) ----
  void attr(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
            hsize_t n = 0) const;  // n 0: scalar
  void attr(hid_t loc, const std::string& name, double v) const;
  void attr(hid_t loc, const std::string& name, long long v) const;
  void attr(hid_t loc, const std::string& name, const std::string& v) const;
  void attr(hid_t loc, const std::string& name, const char* v) const { attr(loc, name, std::string(v)); }
  void attr(hid_t loc, const std::string& name, const std::vector<double>& v) const;
  void attr(hid_t loc, const std::string& name, const std::vector<std::string>& v) const;
  Id string_type() const;
  // A scalar int64 attribute kept open, for a counter rewritten as a file grows (row counts).
  Id counter(hid_t loc, const std::string& name, long long initial = 0) const;
  void set_counter(hid_t counter, long long value, const std::string& name) const;

  // ---- datasets, written whole: rows x cols (cols 0: one-dimensional) ----
  void dataset(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, hsize_t rows, hsize_t cols,
               const void* data, const std::string& units = {}, const Layout& layout = {}) const;
  void doubles(hid_t loc, const std::string& name, const std::vector<double>& v, hsize_t cols = 0,
               const std::string& units = {}, const Layout& layout = {}) const;
  void vec3s(hid_t loc, const std::string& name, const std::vector<Vec3>& v, const std::string& units = {},
             const Layout& layout = {}) const;

  // ---- reading ----
  // Rows of a dataset that must exist with the given columns (0: one-dimensional).
  hsize_t rows(hid_t loc, const std::string& name, hsize_t cols) const;
  void read(hid_t loc, const std::string& name, hid_t mem_type, void* data) const;
  std::vector<double> read_doubles(hid_t loc, const std::string& name, hsize_t cols = 0) const;
  std::vector<Vec3> read_vec3s(hid_t loc, const std::string& name) const;
  template <class T>
  std::vector<T> read_ints(hid_t loc, const std::string& name, hid_t mem_type) const {
    std::vector<T> v(rows(loc, name, 0));
    if (!v.empty()) read(loc, name, mem_type, v.data());
    return v;
  }
  bool has_attr(hid_t loc, const std::string& name) const;
  void read_attr(hid_t loc, const std::string& name, hid_t mem_type, void* data) const;
  std::string read_string(hid_t loc, const std::string& name) const;
  std::vector<std::string> read_strings(hid_t loc, const std::string& name) const;

 private:
  std::string missing(const std::string& what, bool complete) const;
  Id access_properties(Caches caches) const;
  std::string path_;
  std::string kind_;
};

// A dataset that grows by rows (time series): rows x cols (cols 0: one-dimensional), chunked.
class Column {
 public:
  Column() = default;
  Column(const File& file, hid_t group, const std::string& name, hsize_t cols, const std::string& units,
         bool integer = false, hsize_t chunk_rows = 256);
  // An existing column (a resumed run, io/checkpoint.h), cut to its first `rows` rows.
  Column(const File& file, hid_t group, const std::string& name, hsize_t cols, hsize_t rows, bool integer);
  // Appends one row of cols values (one value when one-dimensional).
  void append(const void* row);
  hsize_t rows() const { return rows_; }
  hid_t id() const { return dataset_; }

 private:
  const File* file_ = nullptr;
  std::string name_;
  Id dataset_;
  hsize_t cols_ = 0;
  hsize_t rows_ = 0;
  hid_t mem_type_ = H5T_NATIVE_DOUBLE;
};

}  // namespace soil_dem::io::h5
