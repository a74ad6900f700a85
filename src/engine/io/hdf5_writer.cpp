#include "soil_dem/io/hdf5_writer.h"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include "soil_dem/core/simulation.h"
#include "soil_dem/io/xdmf_writer.h"

namespace soil_dem::io {

namespace {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports the result (the destructor ignores it).
  herr_t close() {
    herr_t r = 0;
    if (id_ >= 0 && closer_) r = closer_(id_);
    id_ = H5I_INVALID_HID;
    return r;
  }
  void reset() { close(); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Innermost description on HDF5's error stack (the automatic printing is switched off).
herr_t walk_error(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (n == 0 && err && err->desc) *out = err->desc;
  return 0;
}

std::string hdf5_message() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, walk_error, &desc);
  H5Eclear2(H5E_DEFAULT);
  return desc;
}

void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

}  // namespace

struct Hdf5FrameWriter::Impl {
  std::string path;
  scene::FrameOutput cfg;
  Handle file;
  Handle frames_group;
  Handle frame_count_attr;
  std::size_t wall_count = 0;
  std::vector<double> buf3;
  std::vector<double> buf1;
  std::vector<std::int64_t> buf_i64;
  std::vector<std::uint16_t> buf_u16;
  std::vector<std::uint8_t> buf_u8;
  std::vector<XdmfFrame> xdmf_frames;

  [[noreturn]] void fail(const std::string& op) const {
    const std::string desc = hdf5_message();
    throw Error(path + ": HDF5 " + op + " failed" + (desc.empty() ? "" : ": " + desc));
  }
  hid_t check(hid_t id, const std::string& op) const {
    if (id < 0) fail(op);
    return id;
  }
  void check(herr_t r, const char* op, const std::string& what) const {
    if (r < 0) fail(std::string(op) + " '" + what + "'");
  }

  Handle plist(hid_t cls, const std::string& what) const {
    return Handle(check(H5Pcreate(cls), "H5Pcreate (" + what + ")"), H5Pclose);
  }

  // Group without time stamps (byte-identical files for identical runs where HDF5 allows).
  Handle create_group(hid_t parent, const std::string& name) const {
    Handle gcpl = plist(H5P_GROUP_CREATE, name);
    check(H5Pset_obj_track_times(gcpl, false), "H5Pset_obj_track_times", name);
    return Handle(check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT),
                        "H5Gcreate2 '" + name + "'"),
                  H5Gclose);
  }

  // ---- attributes ----------------------------------------------------------------------
  void attr_write(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, hsize_t n,
                  bool scalar, const void* data) const {
    Handle space(check(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr),
                       "H5Screate (attribute '" + name + "')"),
                 H5Sclose);
    Handle attr(check(H5Acreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                      "H5Acreate2 '" + name + "'"),
                H5Aclose);
    // An empty array (e.g. wall_names of a scene without walls) has nothing to write.
    if (scalar || n > 0) check(H5Awrite(attr, mem_type, data), "H5Awrite", name);
    check(attr.close(), "H5Aclose", name);
  }
  void attr_double(hid_t loc, const std::string& name, double v) const {
    attr_write(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, true, &v);
  }
  void attr_doubles(hid_t loc, const std::string& name, const std::vector<double>& v) const {
    attr_write(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.size(), false, v.data());
  }
  void attr_i64(hid_t loc, const std::string& name, std::int64_t v) const {
    attr_write(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, 1, true, &v);
  }
  void attr_u64(hid_t loc, const std::string& name, std::uint64_t v) const {
    attr_write(loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, 1, true, &v);
  }
  Handle string_type(const std::string& what) const {
    Handle t(check(H5Tcopy(H5T_C_S1), "H5Tcopy (" + what + ")"), H5Tclose);
    check(H5Tset_size(t, H5T_VARIABLE), "H5Tset_size", what);
    check(H5Tset_cset(t, H5T_CSET_UTF8), "H5Tset_cset", what);
    return t;
  }
  void attr_string(hid_t loc, const std::string& name, const std::string& v) const {
    Handle t = string_type(name);
    const char* p = v.c_str();
    attr_write(loc, name, t, t, 1, true, &p);
  }
  void attr_strings(hid_t loc, const std::string& name, const std::vector<std::string>& v) const {
    Handle t = string_type(name);
    std::vector<const char*> p;
    for (const auto& s : v) p.push_back(s.c_str());
    attr_write(loc, name, t, t, v.size(), false, p.data());
  }

  // ---- datasets --------------------------------------------------------------------------
  // rows x cols (cols == 0: one-dimensional), chunked along rows, shuffle + deflate.
  void dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, hsize_t rows,
               hsize_t cols, const void* data, const char* units) const {
    const int rank = cols ? 2 : 1;
    const hsize_t dims[2] = {rows, cols};
    const hsize_t maxdims[2] = {H5S_UNLIMITED, cols};
    const hsize_t chunk[2] = {std::max<hsize_t>(1, std::min<hsize_t>(rows, 65536)), std::max<hsize_t>(1, cols)};
    Handle space(check(H5Screate_simple(rank, dims, maxdims), "H5Screate_simple '" + name + "'"), H5Sclose);
    Handle dcpl = plist(H5P_DATASET_CREATE, name);
    check(H5Pset_chunk(dcpl, rank, chunk), "H5Pset_chunk", name);
    if (cfg.compression > 0) {
      check(H5Pset_shuffle(dcpl), "H5Pset_shuffle", name);
      check(H5Pset_deflate(dcpl, static_cast<unsigned>(cfg.compression)), "H5Pset_deflate", name);
    }
    check(H5Pset_obj_track_times(dcpl, false), "H5Pset_obj_track_times", name);
    Handle ds(check(H5Dcreate2(parent, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                    "H5Dcreate2 '" + name + "'"),
              H5Dclose);
    if (rows > 0) check(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite", name);
    if (units) attr_string(ds, "units", units);
    check(ds.close(), "H5Dclose", name);
  }
  void vec3s(hid_t parent, const std::string& name, std::size_t rows, const char* units) {
    dataset(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rows, 3, buf3.data(), units);
  }
};

Hdf5FrameWriter::Hdf5FrameWriter(const scene::FrameOutput& cfg, const std::string& path,
                                 const Simulation& sim)
    : path_(path), xdmf_path_(xdmf_path_for(path)), impl_(std::make_unique<Impl>()) {
  silence_hdf5();
  Impl& m = *impl_;
  m.path = path;
  m.cfg = cfg;
  if (cfg.compression < 0 || cfg.compression > 9) {
    throw Error(path + ": frames: compression " + std::to_string(cfg.compression) + " is out of range [0, 9]");
  }
  if (cfg.compression > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) {
    throw Error(path + ": frames: this HDF5 library has no gzip (deflate) filter");
  }
  m.wall_count = sim.walls().size();

  {
    Handle fcpl = m.plist(H5P_FILE_CREATE, "file");
    m.check(H5Pset_obj_track_times(fcpl, false), "H5Pset_obj_track_times", "file");
    // A long run's memory (docs/stability.md#memory-of-long-runs): by default HDF5's metadata
    // cache adapts up to 32 MiB and its free lists keep up to 16 MiB of freed blocks, which a long
    // run writing frames fills over its first few hundred frames. A file written frame after frame
    // and never read back needs neither: both are held to a few MiB.
    Handle fapl = m.plist(H5P_FILE_ACCESS, "file access");
    H5AC_cache_config_t mdc;
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    m.check(H5Pget_mdc_config(fapl, &mdc), "H5Pget_mdc_config", "file");
    mdc.set_initial_size = true;
    mdc.initial_size = 1 << 20;
    mdc.min_size = 1 << 20;
    mdc.max_size = 4 << 20;
    m.check(H5Pset_mdc_config(fapl, &mdc), "H5Pset_mdc_config", "file");
    m.check(H5set_free_list_limits(1 << 20, 1 << 18, 1 << 20, 1 << 18, 1 << 20, 1 << 18), "H5set_free_list_limits",
            "library");
    m.file = Handle(m.check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, fapl), "H5Fcreate"), H5Fclose);
  }

  const scene::SceneConfig& sc = sim.scene();
  const hid_t root = m.file.get();
  m.attr_string(root, "format", "soil_dem frames 1");
  m.attr_string(root, "scene_name", sc.name);
  m.attr_string(root, "scene_source", sc.source);
  m.attr_double(root, "dt_s", sim.dt());
  m.attr_double(root, "critical_dt_s", sim.time_step().critical);
  m.attr_doubles(root, "gravity_m_s2",
                 {sc.simulation.gravity.x, sc.simulation.gravity.y, sc.simulation.gravity.z});
  m.attr_u64(root, "seed", static_cast<std::uint64_t>(sc.simulation.seed));
  m.attr_i64(root, "particle_count_initial", static_cast<std::int64_t>(sim.particles().size()));
  m.attr_string(root, "units",
                "SI: lengths m, velocities m/s, angular velocities rad/s, forces N, time s, "
                "density kg/m^3, Young's modulus Pa; every dataset with a unit carries a 'units' "
                "attribute. Frames hold the active (not removed) particles; contact id_j < 0 is "
                "the wall -1 - id_j; wall_force is the particles' reaction on each wall in "
                "wall_names order");
  std::vector<std::string> names;
  std::vector<double> density, youngs, poisson;
  for (const auto& mat : sc.materials) {
    names.push_back(mat.name);
    density.push_back(mat.density);
    youngs.push_back(mat.youngs_modulus);
    poisson.push_back(mat.poisson_ratio);
  }
  m.attr_strings(root, "material_names", names);
  m.attr_doubles(root, "material_density_kg_m3", density);
  m.attr_doubles(root, "material_youngs_modulus_Pa", youngs);
  m.attr_doubles(root, "material_poisson_ratio", poisson);
  std::vector<std::string> walls;
  for (const Wall& w : sim.walls()) walls.push_back(w.name);
  m.attr_strings(root, "wall_names", walls);
  m.attr_double(root, "frame_interval_s", cfg.interval);
  m.attr_i64(root, "compression", cfg.compression);
  m.attr_i64(root, "contacts", cfg.contacts ? 1 : 0);

  m.frames_group = m.create_group(root, "frames");
  {
    Handle space(m.check(H5Screate(H5S_SCALAR), "H5Screate (frame_count)"), H5Sclose);
    m.frame_count_attr = Handle(m.check(H5Acreate2(m.frames_group, "frame_count", H5T_STD_I64LE, space,
                                                   H5P_DEFAULT, H5P_DEFAULT),
                                        "H5Acreate2 'frame_count'"),
                                H5Aclose);
    const std::int64_t zero = 0;
    m.check(H5Awrite(m.frame_count_attr, H5T_NATIVE_INT64, &zero), "H5Awrite", "frame_count");
  }
  m.check(H5Fflush(m.file, H5F_SCOPE_GLOBAL), "H5Fflush", path);
}

Hdf5FrameWriter::~Hdf5FrameWriter() {
  try {
    close();
  } catch (...) {
    // a destructor must not throw; the last flushed frame is on disk
  }
}

std::int64_t Hdf5FrameWriter::file_id() const { return impl_ ? impl_->file.get() : -1; }

void Hdf5FrameWriter::close() {
  if (!impl_ || !impl_->file.valid()) return;
  Impl& m = *impl_;
  m.frame_count_attr.close();
  m.frames_group.close();
  if (m.file.close() < 0) m.fail("H5Fclose");
}

void Hdf5FrameWriter::write(const Simulation& sim) { write(sim, sim.time(), sim.step_count()); }

void Hdf5FrameWriter::write(const Simulation& sim, double time_s, long step) {
  Impl& m = *impl_;
  if (!m.file.valid()) throw Error(path_ + ": frames file is closed");
  const ParticleState& s = sim.particles();
  if (sim.walls().size() != m.wall_count) {
    throw Error(path_ + ": the number of walls changed during the run");
  }

  std::vector<std::size_t> active;
  active.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.active(i)) active.push_back(i);
  const std::size_t n = active.size();

  char name[32];
  std::snprintf(name, sizeof name, "%06ld", frames_);
  {
    Handle g = m.create_group(m.frames_group, name);
    m.attr_double(g, "time_s", time_s);
    m.attr_i64(g, "step", step);

    auto gather3 = [&](const std::vector<Vec3>& v) {
      m.buf3.resize(3 * n);
      for (std::size_t k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c) m.buf3[3 * k + c] = v[active[k]][c];
    };
    gather3(s.position);
    m.vec3s(g, "position", n, "m");
    gather3(s.velocity);
    m.vec3s(g, "velocity", n, "m/s");
    gather3(s.angular_velocity);
    m.vec3s(g, "angular_velocity", n, "rad/s");
    gather3(s.force);
    m.vec3s(g, "force", n, "N");

    m.buf1.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf1[k] = s.radius[active[k]];
    m.dataset(g, "radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, 0, m.buf1.data(), "m");
    m.buf_u16.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf_u16[k] = s.material[active[k]];
    m.dataset(g, "material", H5T_STD_U16LE, H5T_NATIVE_UINT16, n, 0, m.buf_u16.data(), nullptr);
    m.buf_i64.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf_i64[k] = s.id[active[k]];
    m.dataset(g, "id", H5T_STD_I64LE, H5T_NATIVE_INT64, n, 0, m.buf_i64.data(), nullptr);
    m.buf_u8.resize(n);
    for (std::size_t k = 0; k < n; ++k) m.buf_u8[k] = s.flags[active[k]];
    m.dataset(g, "flags", H5T_STD_U8LE, H5T_NATIVE_UINT8, n, 0, m.buf_u8.data(), nullptr);

    const auto& walls = sim.walls();
    m.buf3.resize(3 * walls.size());
    for (std::size_t w = 0; w < walls.size(); ++w)
      for (int c = 0; c < 3; ++c) m.buf3[3 * w + c] = walls[w].force[c];
    m.vec3s(g, "wall_force", walls.size(), "N");

    if (m.cfg.contacts) {
      const std::vector<ContactRecord> contacts = sim.contacts();
      const std::size_t nc = contacts.size();
      Handle cg = m.create_group(g, "contacts");
      m.buf_i64.resize(nc);
      for (std::size_t k = 0; k < nc; ++k) m.buf_i64[k] = contacts[k].id_i;
      m.dataset(cg, "id_i", H5T_STD_I64LE, H5T_NATIVE_INT64, nc, 0, m.buf_i64.data(), nullptr);
      for (std::size_t k = 0; k < nc; ++k) m.buf_i64[k] = contacts[k].id_j;
      m.dataset(cg, "id_j", H5T_STD_I64LE, H5T_NATIVE_INT64, nc, 0, m.buf_i64.data(), nullptr);
      m.buf3.resize(3 * nc);
      for (std::size_t k = 0; k < nc; ++k)
        for (int c = 0; c < 3; ++c) m.buf3[3 * k + c] = contacts[k].point[c];
      m.vec3s(cg, "point", nc, "m");
      for (std::size_t k = 0; k < nc; ++k)
        for (int c = 0; c < 3; ++c) m.buf3[3 * k + c] = contacts[k].force_i[c];
      m.vec3s(cg, "force", nc, "N");
      m.buf1.resize(nc);
      for (std::size_t k = 0; k < nc; ++k) m.buf1[k] = contacts[k].overlap;
      m.dataset(cg, "overlap", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nc, 0, m.buf1.data(), "m");
      m.check(cg.close(), "H5Gclose", std::string(name) + "/contacts");
    }
    m.check(g.close(), "H5Gclose", name);
  }
  // The frame group is complete: count it, then flush.
  const std::int64_t count = frames_ + 1;
  m.check(H5Awrite(m.frame_count_attr, H5T_NATIVE_INT64, &count), "H5Awrite", "frames/frame_count");
  m.check(H5Fflush(m.file, H5F_SCOPE_GLOBAL), "H5Fflush", "frame " + std::string(name));
  frames_ = count;
  m.xdmf_frames.push_back({"/frames/" + std::string(name), time_s, n});
  const std::size_t slash = path_.find_last_of('/');
  write_xdmf(xdmf_path_, slash == std::string::npos ? path_ : path_.substr(slash + 1), m.xdmf_frames);
}

}  // namespace soil_dem::io
