#include "engine/checkpoint.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <type_traits>
#include <vector>

#include "engine/param_table.h"
#include "engine/simulation.h"

namespace hopper {

namespace {

constexpr uint32_t kByteOrderMark = 0x01020304u;
constexpr size_t kMaxNameBytes = 128;
// bounds that no valid run reaches and that keep a crafted file from making
// the engine loop or allocate without end
constexpr double kMaxWallGrainsPerChain = 67108864;   // 2^26
constexpr double kMaxGridCellsRestored = 134217728;   // 2^27
constexpr double kMaxCellIndex = 1073741824;          // 2^30, well inside int

enum class Elem : uint8_t { F64 = 1, F32 = 2, U32 = 3, I64 = 4, U8 = 5, U64 = 6 };

template <class T>
constexpr Elem elem_of() {
  if constexpr (std::is_same_v<T, double>) return Elem::F64;
  else if constexpr (std::is_same_v<T, float>) return Elem::F32;
  else if constexpr (std::is_same_v<T, uint32_t>) return Elem::U32;
  else if constexpr (std::is_same_v<T, int64_t>) return Elem::I64;
  else if constexpr (std::is_same_v<T, uint8_t>) return Elem::U8;
  else return Elem::U64;
}

size_t elem_size(Elem e) {
  switch (e) {
    case Elem::F64: case Elem::I64: case Elem::U64: return 8;
    case Elem::F32: case Elem::U32: return 4;
    case Elem::U8: return 1;
  }
  return 0;
}

const char* elem_name(Elem e) {
  switch (e) {
    case Elem::F64: return "f64";
    case Elem::F32: return "f32";
    case Elem::U32: return "u32";
    case Elem::I64: return "i64";
    case Elem::U8: return "u8";
    case Elem::U64: return "u64";
  }
  return "?";
}

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

template <class T>
T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

class Writer {
 public:
  template <class T>
  void array(std::string_view name, const T* data, size_t n) {
    put<uint16_t>(payload_, static_cast<uint16_t>(name.size()));
    payload_.append(name);
    put<uint8_t>(payload_, static_cast<uint8_t>(elem_of<T>()));
    put<uint64_t>(payload_, n);
    if (n > 0) payload_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
    ++records_;
  }
  template <class T, class A>
  void array(std::string_view name, const std::vector<T, A>& v) {
    array(name, v.data(), v.size());
  }
  template <class T>
  void scalar(std::string_view name, T v) {
    array(name, &v, 1);
  }
  void flag(std::string_view name, bool v) { scalar<uint8_t>(name, v ? 1 : 0); }
  void text(std::string_view name, const std::string& s) {
    array(name, reinterpret_cast<const uint8_t*>(s.data()), s.size());
  }

  std::string finish() const {
    std::string out;
    out.reserve(kCheckpointHeaderBytes + payload_.size() + kCheckpointTrailerBytes);
    out.append(kCheckpointMagic, sizeof kCheckpointMagic);
    put<uint32_t>(out, kCheckpointVersion);
    put<uint32_t>(out, kByteOrderMark);
    put<uint64_t>(out, payload_.size());
    put<uint64_t>(out, records_);
    out.append(payload_);
    put<uint64_t>(out, fnv1a64(out.data(), out.size()));
    return out;
  }

 private:
  std::string payload_;
  uint64_t records_ = 0;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : source_(source) {
    const size_t size = bytes.size();
    const size_t min = kCheckpointHeaderBytes + kCheckpointTrailerBytes;
    if (size < sizeof kCheckpointMagic ||
        std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0) {
      if (size < sizeof kCheckpointMagic &&
          std::memcmp(bytes.data(), kCheckpointMagic, size) == 0)
        fail("truncated: " + std::to_string(size) + " bytes; a checkpoint has at least " +
             std::to_string(min));
      fail("not a hopper checkpoint (it does not begin with \"HOPPERCK\")");
    }
    if (size < min)
      fail("truncated: " + std::to_string(size) + " bytes; a checkpoint has at least " +
           std::to_string(min));
    const char* h = bytes.data();
    const uint32_t version = get<uint32_t>(h + 8);
    const uint32_t bom = get<uint32_t>(h + 12);
    if (bom != kByteOrderMark) {
      uint32_t swapped = ((bom & 0xffu) << 24) | ((bom & 0xff00u) << 8) |
                         ((bom >> 8) & 0xff00u) | (bom >> 24);
      if (swapped == kByteOrderMark)
        fail("written on a machine of the other byte order; this hopper cannot read it");
      fail("corrupt header (byte-order mark " + hex(bom) + ")");
    }
    if (version != kCheckpointVersion)
      fail("checkpoint format version " + std::to_string(version) +
           "; this hopper reads version " + std::to_string(kCheckpointVersion) +
           " only (written by another version of hopper)");
    const uint64_t payload = get<uint64_t>(h + 16);
    const uint64_t records = get<uint64_t>(h + 24);
    const uint64_t have = size - min;
    if (payload > have)
      fail("truncated: the header promises " + std::to_string(payload) +
           " bytes of records, the file holds " + std::to_string(have));
    if (payload < have)
      fail("corrupt: " + std::to_string(have - payload) +
           " bytes beyond the end the header gives");
    const uint64_t stored = get<uint64_t>(h + size - kCheckpointTrailerBytes);
    const uint64_t computed = fnv1a64(h, size - kCheckpointTrailerBytes);
    if (stored != computed)
      fail("corrupt: checksum mismatch (stored " + hex(stored) + ", computed " + hex(computed) +
           ")");
    parse(h + kCheckpointHeaderBytes, payload, records);
  }

  template <class T>
  std::vector<T> array(const std::string& name, int64_t expected = -1) {
    Record& r = take(name, elem_of<T>());
    if (expected >= 0 && r.count != static_cast<uint64_t>(expected))
      fail("record '" + name + "' holds " + std::to_string(r.count) + " values; expected " +
           std::to_string(expected));
    std::vector<T> v(r.count);
    if (r.count > 0) std::memcpy(v.data(), r.data, r.count * sizeof(T));
    return v;
  }
  template <class T>
  T scalar(const std::string& name) {
    return array<T>(name, 1)[0];
  }
  bool flag(const std::string& name) {
    uint8_t v = scalar<uint8_t>(name);
    if (v > 1) fail("record '" + name + "' = " + std::to_string(v) + "; expected 0 or 1");
    return v != 0;
  }
  std::string text(const std::string& name) {
    Record& r = take(name, Elem::U8);
    return std::string(r.data, r.count);
  }

  // every record must have been read: one left over is of a format this
  // reader does not know
  void finish() const {
    for (const auto& [name, r] : records_)
      if (!r.used) fail("unknown record '" + name + "' (written by another version of hopper?)");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw CheckpointError(source_ + ": " + what);
  }
  const std::string& source() const { return source_; }

 private:
  struct Record {
    Elem type;
    uint64_t count;
    const char* data;
    bool used = false;
  };

  static std::string hex(uint64_t v) {
    char b[24];
    std::snprintf(b, sizeof b, "0x%llx", static_cast<unsigned long long>(v));
    return b;
  }

  void parse(const char* p, uint64_t n, uint64_t records) {
    uint64_t at = 0;
    for (uint64_t k = 0; k < records; ++k) {
      auto need = [&](uint64_t bytes, const char* what) {
        if (bytes > n - at)
          fail("corrupt: record " + std::to_string(k) + " runs past the end (" + what + ")");
      };
      need(2, "name length");
      const uint16_t len = get<uint16_t>(p + at);
      at += 2;
      if (len == 0 || len > kMaxNameBytes)
        fail("corrupt: record " + std::to_string(k) + " has a name of " + std::to_string(len) +
             " bytes");
      need(len, "name");
      std::string name(p + at, len);
      at += len;
      for (char c : name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_'))
          fail("corrupt: record " + std::to_string(k) + " has a malformed name");
      need(9, "type and count");
      const uint8_t type = get<uint8_t>(p + at);
      const uint64_t count = get<uint64_t>(p + at + 1);
      at += 9;
      if (type < 1 || type > 6)
        fail("corrupt: record '" + name + "' has an unknown type " + std::to_string(type));
      const size_t es = elem_size(static_cast<Elem>(type));
      if (count > (n - at) / es)
        fail("corrupt: record '" + name + "' runs past the end (" + std::to_string(count) +
             " values)");
      if (records_.count(name)) fail("corrupt: record '" + name + "' appears twice");
      records_[name] = Record{static_cast<Elem>(type), count, p + at};
      at += count * es;
    }
    if (at != n)
      fail("corrupt: " + std::to_string(n - at) + " bytes after the last of " +
           std::to_string(records) + " records");
  }

  Record& take(const std::string& name, Elem type) {
    auto it = records_.find(name);
    if (it == records_.end())
      fail("lacks the record '" + name + "' (written by another version of hopper?)");
    if (it->second.type != type)
      fail("record '" + name + "' holds " + elem_name(it->second.type) + " values; expected " +
           elem_name(type));
    if (it->second.used) fail("record '" + name + "' read twice");
    it->second.used = true;
    return it->second;
  }

  std::string source_;
  std::map<std::string, Record> records_;
};

// a grain or list array read back (the engine's arrays have their own allocator)
template <class V, class T>
void assign_from(V& dst, const std::vector<T>& src) {
  dst.assign(src.begin(), src.end());
}

template <class V>
bool all_finite(const V& v) {
  for (auto x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

template <class V>
bool all_positive(const V& v) {
  for (auto x : v)
    if (!(x > 0) || !std::isfinite(x)) return false;
  return true;
}

// a CSR row index over `n` rows whose entries number `entries`
bool valid_csr(const BigVector<uint32_t>& row, size_t n, size_t entries) {
  if (row.size() != n + 1 || row[0] != 0 || row[n] != entries) return false;
  for (size_t i = 0; i < n; ++i)
    if (row[i] > row[i + 1]) return false;
  return true;
}

}  // namespace

uint64_t fnv1a64(const void* data, size_t n, uint64_t h) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

// Saves and restores every field of a Simulation (and of its HopperWalls);
// save() and restore() list the same records in the same order.
struct CheckpointAccess {
  static void save(Writer& w, const Simulation& s, const std::string& note) {
    w.text("note", note);
    // parameters, with their live changes
    for (const FieldSpec& f : param_table()) {
      const std::string name = std::string("param.") + f.key;
      Params& p = const_cast<Params&>(s.p_);
      switch (f.kind) {
        case FieldKind::Real: w.scalar<double>(name, *f.real(p)); break;
        case FieldKind::Integer: w.scalar<int64_t>(name, *f.integer(p)); break;
        case FieldKind::Boolean: w.flag(name, *f.boolean(p)); break;
        case FieldKind::Text: w.text(name, *f.text(p)); break;
        case FieldKind::Choice: w.text(name, field_to_string(p, f)); break;
      }
    }
    // the container
    w.scalar<double>("hopper.width_cm", s.hopper_.width_cm_);
    w.scalar<double>("hopper.height_cm", s.hopper_.height_cm_);
    w.scalar<double>("hopper.wall_d_cm", s.hopper_.wall_d_cm_);
    w.array("hopper.small_left", s.hopper_.small_[0]);
    w.array("hopper.small_right", s.hopper_.small_[1]);
    save_shape(w, "shape", s.shape_);
    save_shape(w, "target", s.target_);
    // wall grains
    w.array("walls.x", s.w_.x);
    w.array("walls.y", s.w_.y);
    w.array("walls.d", s.w_.d);
    w.array("walls.id", s.w_.id);
    w.array("walls.vx", s.wvx_);
    w.array("walls.vy", s.wvy_);
    // grains, in slot order
    const Grains& g = s.g_;
    w.array("grains.x", g.x);
    w.array("grains.y", g.y);
    w.array("grains.vx", g.vx);
    w.array("grains.vy", g.vy);
    w.array("grains.ax", g.ax);
    w.array("grains.ay", g.ay);
    w.array("grains.omega", g.omega);
    w.array("grains.alpha", g.alpha);
    w.array("grains.d", g.d);
    w.array("grains.m", g.m);
    w.array("grains.inv_m", g.inv_m);
    w.array("grains.inv_I", g.inv_I);
    w.array("grains.x_ref", g.x_ref);
    w.array("grains.y_ref", g.y_ref);
    w.array("grains.layer", g.layer);
    w.array("grains.id", g.id);
    // the Verlet list, its springs and the springs saved for the next build
    const NeighborList& L = s.nl_;
    w.array("list.row", L.row);
    w.array("list.col", L.col);
    w.array("list.ds", L.ds);
    w.array("list.wrow", L.wrow);
    w.array("list.wcol", L.wcol);
    w.array("list.wds", L.wds);
    w.scalar<double>("list.grid_x_min_cm", L.grid.x_min);
    w.scalar<double>("list.grid_y_min_cm", L.grid.y_min);
    w.scalar<double>("list.grid_cell_cm", L.grid.cell);
    w.scalar<int64_t>("list.grid_nx", L.grid.nx);
    w.scalar<int64_t>("list.grid_ny", L.grid.ny);
    w.scalar<int64_t>("list.builds", L.builds);
    save_saved(w, "list.saved_pairs", L.saved_pairs);
    save_saved(w, "list.saved_walls", L.saved_walls);
    // the time-step check, as the run reported it
    w.scalar<double>("dt_check.dt_s", s.dt_check_.dt_s);
    w.scalar<double>("dt_check.t_c_s", s.dt_check_.t_c_s);
    w.flag("dt_check.warn", s.dt_check_.warn);
    w.flag("dt_check.refuse", s.dt_check_.refuse);
    w.text("dt_check.message", s.dt_check_.message);
    // the rest of the run's state
    w.scalar<double>("sim.gx_cm_s2", s.gx_);
    w.scalar<double>("sim.gy_cm_s2", s.gy_);
    w.scalar<double>("sim.y_remove_cm", s.y_remove_);
    w.flag("sim.outflow_enabled", s.outflow_enabled_);
    w.flag("sim.hopper_scene", s.hopper_scene_);
    w.flag("sim.need_rebuild", s.need_rebuild_);
    w.flag("sim.history_saved", s.history_saved_);
    w.flag("sim.walls_moving", s.walls_moving_);
    w.scalar<double>("sim.wall_disp_cm", s.wall_disp_);
    w.scalar<double>("sim.skin_cm", s.skin_);
    w.scalar<int64_t>("sim.steps", s.steps_);
    w.scalar<int64_t>("sim.total", s.total_);
    w.scalar<int64_t>("sim.removed", s.removed_);
    w.scalar<int64_t>("sim.passed", s.passed_);
    w.scalar<int64_t>("sim.reinserted", s.reinserted_);
    w.scalar<int64_t>("sim.rebuilds_since_sort", s.rebuilds_since_sort_);
    w.scalar<uint64_t>("sim.reinsert_counter", s.reinsert_counter_);
  }

  static void restore(Reader& r, Simulation& s, int64_t threads) {
    // parameters: every key of the table, each checked against its range
    Params p;
    for (const FieldSpec& f : param_table()) {
      const std::string name = std::string("param.") + f.key;
      try {
        switch (f.kind) {
          case FieldKind::Real: set_field_real(p, f, r.scalar<double>(name)); break;
          case FieldKind::Integer: {
            int64_t v = r.scalar<int64_t>(name);
            if (v < f.min || v > f.max)
              throw ParamError(std::string(f.key) + " = " + std::to_string(v) +
                               ": out of range; allowed: " + range_text(f));
            *f.integer(p) = v;
            break;
          }
          case FieldKind::Boolean: *f.boolean(p) = r.flag(name); break;
          case FieldKind::Text:
          case FieldKind::Choice: set_field(p, f, r.text(name)); break;
        }
      } catch (const CheckpointError&) {
        throw;
      } catch (const ParamError& e) {
        r.fail(std::string("parameter ") + e.what());
      }
    }
    if (threads > 0) p.run.threads = threads;
    s.p_ = p;

    // the container
    HopperWalls& hw = s.hopper_;
    hw.width_cm_ = r.scalar<double>("hopper.width_cm");
    hw.height_cm_ = r.scalar<double>("hopper.height_cm");
    hw.wall_d_cm_ = r.scalar<double>("hopper.wall_d_cm");
    hw.small_[0] = r.array<uint8_t>("hopper.small_left");
    hw.small_[1] = r.array<uint8_t>("hopper.small_right");
    // a hand-made scene has no container (all zero) unless it was given one
    s.hopper_scene_ = r.flag("sim.hopper_scene");
    const bool none = !s.hopper_scene_ && hw.width_cm_ == 0 && hw.height_cm_ == 0 &&
                      hw.wall_d_cm_ == 0;
    if (!none && (!(hw.width_cm_ > 0 && hw.height_cm_ > 0 && hw.wall_d_cm_ > 0) ||
                  !std::isfinite(hw.width_cm_ + hw.height_cm_ + hw.wall_d_cm_) ||
                  (hw.width_cm_ + hw.height_cm_) / (0.2 * hw.wall_d_cm_) > kMaxWallGrainsPerChain))
      r.fail("the container's size is out of range (width " + std::to_string(hw.width_cm_) +
             " cm, height " + std::to_string(hw.height_cm_) + " cm, wall grains " +
             std::to_string(hw.wall_d_cm_) + " cm)");
    for (int c = 0; c < 2; ++c)
      for (uint8_t v : hw.small_[c])
        if (v > 1) r.fail("the wall roughness pattern holds values other than 0 and 1");
    s.shape_ = restore_shape(r, "shape", none ? 1e300 : hw.width_cm_);
    s.target_ = restore_shape(r, "target", none ? 1e300 : hw.width_cm_);

    // wall grains
    WallGrains& w = s.w_;
    w.x = r.array<double>("walls.x");
    const int64_t nw = static_cast<int64_t>(w.x.size());
    w.y = r.array<double>("walls.y", nw);
    w.d = r.array<double>("walls.d", nw);
    w.id = r.array<uint32_t>("walls.id", nw);
    s.wvx_ = r.array<double>("walls.vx", nw);
    s.wvy_ = r.array<double>("walls.vy", nw);
    if (!all_finite(w.x) || !all_finite(w.y) || !all_finite(w.d) || !all_finite(s.wvx_) ||
        !all_finite(s.wvy_))
      r.fail("wall grains hold values that are not finite numbers");
    for (double d : w.d)
      if (d < 0) r.fail("a wall grain has a negative diameter");

    // grains
    Grains& g = s.g_;
    assign_from(g.x, r.array<double>("grains.x"));
    const int64_t n = static_cast<int64_t>(g.x.size());
    assign_from(g.y, r.array<double>("grains.y", n));
    assign_from(g.vx, r.array<double>("grains.vx", n));
    assign_from(g.vy, r.array<double>("grains.vy", n));
    assign_from(g.ax, r.array<double>("grains.ax", n));
    assign_from(g.ay, r.array<double>("grains.ay", n));
    assign_from(g.omega, r.array<double>("grains.omega", n));
    assign_from(g.alpha, r.array<double>("grains.alpha", n));
    assign_from(g.d, r.array<double>("grains.d", n));
    assign_from(g.m, r.array<double>("grains.m", n));
    assign_from(g.inv_m, r.array<double>("grains.inv_m", n));
    assign_from(g.inv_I, r.array<double>("grains.inv_I", n));
    assign_from(g.x_ref, r.array<double>("grains.x_ref", n));
    assign_from(g.y_ref, r.array<double>("grains.y_ref", n));
    assign_from(g.layer, r.array<float>("grains.layer", n));
    assign_from(g.id, r.array<uint32_t>("grains.id", n));
    for (const auto* v : {&g.x, &g.y, &g.vx, &g.vy, &g.ax, &g.ay, &g.omega, &g.alpha, &g.x_ref,
                          &g.y_ref})
      if (!all_finite(*v)) r.fail("grains hold values that are not finite numbers");
    if (!all_finite(g.layer)) r.fail("grain layers hold values that are not finite numbers");
    if (!all_positive(g.d) || !all_positive(g.m) || !all_positive(g.inv_m) ||
        !all_positive(g.inv_I))
      r.fail("grain sizes or masses that are not positive finite numbers");

    // the Verlet list
    NeighborList& L = s.nl_;
    assign_from(L.row, r.array<uint32_t>("list.row", n + 1));
    assign_from(L.col, r.array<uint32_t>("list.col"));
    const int64_t np = static_cast<int64_t>(L.col.size());
    assign_from(L.ds, r.array<double>("list.ds", np));
    assign_from(L.wrow, r.array<uint32_t>("list.wrow", n + 1));
    assign_from(L.wcol, r.array<uint32_t>("list.wcol"));
    assign_from(L.wds, r.array<double>("list.wds", static_cast<int64_t>(L.wcol.size())));
    L.grid.x_min = r.scalar<double>("list.grid_x_min_cm");
    L.grid.y_min = r.scalar<double>("list.grid_y_min_cm");
    L.grid.cell = r.scalar<double>("list.grid_cell_cm");
    const int64_t gnx = r.scalar<int64_t>("list.grid_nx");
    const int64_t gny = r.scalar<int64_t>("list.grid_ny");
    L.builds = r.scalar<int64_t>("list.builds");
    L.saved_pairs = restore_saved(r, "list.saved_pairs");
    L.saved_walls = restore_saved(r, "list.saved_walls");
    if (!std::isfinite(L.grid.x_min) || !std::isfinite(L.grid.y_min) ||
        !(L.grid.cell > 0) || !std::isfinite(L.grid.cell) || gnx < 1 || gny < 1 ||
        static_cast<double>(gnx) * static_cast<double>(gny) > kMaxGridCellsRestored)
      r.fail("the neighbour grid is out of range");
    L.grid.nx = static_cast<int>(gnx);
    L.grid.ny = static_cast<int>(gny);
    check_list(r, L, static_cast<size_t>(n), w.size());
    L.index_entries(g);
    auto in_grid = [&](double x, double y) {
      double cx = (x - L.grid.x_min) / L.grid.cell, cy = (y - L.grid.y_min) / L.grid.cell;
      return std::fabs(cx) < kMaxCellIndex && std::fabs(cy) < kMaxCellIndex;
    };
    for (int64_t i = 0; i < n; ++i)
      if (!in_grid(g.x[i], g.y[i]) || !in_grid(g.x_ref[i], g.y_ref[i]))
        r.fail("grain " + std::to_string(i) + " lies far outside the neighbour grid");
    for (int64_t k = 0; k < nw; ++k)
      if (!in_grid(w.x[k], w.y[k]))
        r.fail("wall grain " + std::to_string(k) + " lies far outside the neighbour grid");
    if (!all_finite(L.ds) || !all_finite(L.wds))
      r.fail("the contact springs hold values that are not finite numbers");

    // the time-step check
    s.dt_check_.dt_s = r.scalar<double>("dt_check.dt_s");
    s.dt_check_.t_c_s = r.scalar<double>("dt_check.t_c_s");
    s.dt_check_.warn = r.flag("dt_check.warn");
    s.dt_check_.refuse = r.flag("dt_check.refuse");
    s.dt_check_.message = r.text("dt_check.message");

    // the rest of the run's state
    s.gx_ = r.scalar<double>("sim.gx_cm_s2");
    s.gy_ = r.scalar<double>("sim.gy_cm_s2");
    s.y_remove_ = r.scalar<double>("sim.y_remove_cm");
    s.outflow_enabled_ = r.flag("sim.outflow_enabled");
    s.need_rebuild_ = r.flag("sim.need_rebuild");
    s.history_saved_ = r.flag("sim.history_saved");
    s.walls_moving_ = r.flag("sim.walls_moving");
    s.wall_disp_ = r.scalar<double>("sim.wall_disp_cm");
    s.skin_ = r.scalar<double>("sim.skin_cm");
    s.steps_ = r.scalar<int64_t>("sim.steps");
    s.total_ = r.scalar<int64_t>("sim.total");
    s.removed_ = r.scalar<int64_t>("sim.removed");
    s.passed_ = r.scalar<int64_t>("sim.passed");
    s.reinserted_ = r.scalar<int64_t>("sim.reinserted");
    s.rebuilds_since_sort_ = r.scalar<int64_t>("sim.rebuilds_since_sort");
    s.reinsert_counter_ = r.scalar<uint64_t>("sim.reinsert_counter");
    if (!std::isfinite(s.gx_) || !std::isfinite(s.gy_) || !std::isfinite(s.y_remove_) ||
        !std::isfinite(s.wall_disp_) || s.wall_disp_ < 0 || !(s.skin_ > 0) ||
        !std::isfinite(s.skin_))
      r.fail("the run's gravity, outflow line or list skin is out of range");
    if (s.steps_ < 0 || s.removed_ < 0 || s.passed_ < 0 || s.reinserted_ < 0 ||
        s.rebuilds_since_sort_ < 0 || L.builds < 0)
      r.fail("a counter is negative");
    const double max_total = find_field("particles.count")->max;
    if (s.total_ < n || static_cast<double>(s.total_) > max_total || n + s.removed_ != s.total_)
      r.fail("the grain count does not add up: " + std::to_string(n) + " in the hopper + " +
             std::to_string(s.removed_) + " removed != " + std::to_string(s.total_) + " total");
    if (s.hopper_scene_ && s.total_ != s.p_.particles.count)
      r.fail("the grain total " + std::to_string(s.total_) + " differs from particles.count = " +
             std::to_string(s.p_.particles.count));
    // ids: each grain's stable identity, unique and below the total
    std::vector<uint32_t> ids(g.id.begin(), g.id.end());
    std::sort(ids.begin(), ids.end());
    for (size_t i = 0; i < ids.size(); ++i)
      if (ids[i] >= static_cast<uint64_t>(s.total_) || (i > 0 && ids[i] == ids[i - 1]))
        r.fail("grain ids are not unique ids below the total " + std::to_string(s.total_));

    // scratch that a step rebuilds, sized for this run
    s.leaving_.clear();
    if (!s.pool_ || s.pool_->size() != static_cast<int>(s.p_.run.threads))
      s.pool_ = std::make_unique<ThreadPool>(static_cast<int>(s.p_.run.threads));
    s.drift_.assign(static_cast<size_t>(s.pool_->size()), Simulation::DriftSlot{});
  }

 private:
  static void save_shape(Writer& w, const std::string& name, const WallShape& sh) {
    const double v[4] = {sh.theta_deg, sh.outlet_cm, sh.roughness, sh.gate};
    w.array<double>(name, v, 4);
  }
  static WallShape restore_shape(Reader& r, const std::string& name, double width_cm) {
    std::vector<double> v = r.array<double>(name, 4);
    WallShape sh;
    sh.theta_deg = v[0];
    sh.outlet_cm = v[1];
    sh.roughness = v[2];
    sh.gate = v[3];
    if (!(sh.theta_deg >= 10 && sh.theta_deg <= 180) ||
        !(sh.outlet_cm >= 0 && sh.outlet_cm <= width_cm) ||
        !(sh.roughness >= 0 && sh.roughness <= 0.8) || !(sh.gate >= 0 && sh.gate <= 1))
      r.fail("the wall geometry '" + name + "' is out of range");
    return sh;
  }
  static void save_saved(Writer& w, const std::string& name,
                         const std::vector<NeighborList::Saved>& v) {
    std::vector<uint32_t> a(v.size()), b(v.size());
    std::vector<double> ds(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      a[i] = v[i].a;
      b[i] = v[i].b;
      ds[i] = v[i].ds;
    }
    w.array(name + "_a", a);
    w.array(name + "_b", b);
    w.array(name + "_ds", ds);
  }
  static std::vector<NeighborList::Saved> restore_saved(Reader& r, const std::string& name) {
    std::vector<uint32_t> a = r.array<uint32_t>(name + "_a");
    const int64_t n = static_cast<int64_t>(a.size());
    std::vector<uint32_t> b = r.array<uint32_t>(name + "_b", n);
    std::vector<double> ds = r.array<double>(name + "_ds", n);
    if (!all_finite(ds)) r.fail("saved springs hold values that are not finite numbers");
    std::vector<NeighborList::Saved> v(a.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = {a[i], b[i], ds[i]};
    return v;
  }
  // the list's index arrays: the force loops index grains and wall grains
  // through them without checks, so every entry is checked here
  static void check_list(Reader& r, const NeighborList& L, size_t n, size_t nw) {
    if (!valid_csr(L.row, n, L.col.size())) r.fail("the pair list's row index is inconsistent");
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = L.row[i]; k < L.row[i + 1]; ++k)
        if (L.col[k] <= i || L.col[k] >= n) r.fail("the pair list names a grain out of range");
    if (!valid_csr(L.wrow, n, L.wcol.size()))
      r.fail("the wall list's row index is inconsistent");
    for (uint32_t k : L.wcol)
      if (k >= nw) r.fail("the wall list names a wall grain out of range");
  }
};

std::string checkpoint_bytes(const Simulation& sim, const std::string& note) {
  Writer w;
  CheckpointAccess::save(w, sim, note);
  return w.finish();
}

RestoredRun restore_checkpoint(std::string_view bytes, const std::string& source,
                               int64_t threads) {
  if (threads < 0 || threads > 256)
    throw CheckpointError("--threads " + std::to_string(threads) + ": allowed: [1, 256]");
  Reader r(bytes, source);
  RestoredRun out;
  out.note = r.text("note");
  // an empty scene of the default parameters: cheap to make, then every
  // field is replaced from the file
  out.sim = std::make_unique<Simulation>(Params{}, Scene{});
  CheckpointAccess::restore(r, *out.sim, threads);
  r.finish();
  return out;
}

RestoredRun load_checkpoint_file(const std::string& path, int64_t threads, uint64_t max_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw CheckpointError(path + ": cannot read the checkpoint: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw CheckpointError(path + ": not a regular file, so not a checkpoint");
  const uint64_t size = static_cast<uint64_t>(st.st_size);
  if (max_bytes > 0 && size > max_bytes)
    throw CheckpointError(path + ": " + std::to_string(size) +
                          " bytes is larger than a checkpoint of this machine can be; allowed: "
                          "at most " + std::to_string(max_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot read the checkpoint: " + std::strerror(errno));
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<uint64_t>(in.gcount()) != size)
    throw CheckpointError(path + ": the file changed while it was read");
  return restore_checkpoint(bytes, path, threads);
}

}  // namespace hopper
