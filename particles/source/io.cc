#include <shearzone/common/files.h>
#include <shearzone/common/hash.h>
#include <shearzone/common/parameters.h>
#include <shearzone/particles/io.h>
#include <shearzone/particles/lammps.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <algorithm>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <type_traits>

namespace shearzone::particles
{
  namespace fs = std::filesystem;

  namespace
  {
    /// Write an N x columns dataset (columns 1: a vector) of @p data
    /// (float64 or int64 in the file, as T) with its "units" attribute,
    /// through the HDF5 high-level API.
    template <typename T>
    void typed_dataset(const hid_t file, const char *name, const T *data,
                       const std::size_t n, const std::size_t columns,
                       const char *units, bool &ok)
    {
      static_assert(std::is_same_v<T, double> ||
                    std::is_same_v<T, std::int64_t>);
      const hid_t type = std::is_floating_point_v<T> ? H5T_NATIVE_DOUBLE :
                                                       H5T_NATIVE_INT64;
      const hsize_t dims[2] = {n, columns};
      ok = ok &&
           H5LTmake_dataset(file, name, columns == 1 ? 1 : 2, dims, type,
                            data) >= 0 &&
           H5LTset_attribute_string(file, name, "units", units) >= 0;
    }

    void dataset(const hid_t file, const char *name, const double *data,
                 const std::size_t n, const std::size_t columns,
                 const char *units, bool &ok)
    {
      typed_dataset(file, name, data, n, columns, units, ok);
    }

    /// A float64 attribute of @p n values on the file's root group.
    void attribute(const hid_t file, const char *name, const double *data,
                   const std::size_t n, bool &ok)
    {
      ok = ok && H5LTset_attribute_double(file, "/", name, data, n) >= 0;
    }

    /// Close the HDF5 file @p h written as @p tmp and rename it to @p file;
    /// on any failure remove @p tmp and throw OutputError naming @p what.
    void close_and_commit(const hid_t h, const std::string &tmp,
                          const std::string &file, bool ok,
                          const std::string &what)
    {
      ok = (H5Fclose(h) >= 0) && ok;
      std::error_code ec;
      if (ok)
        fs::rename(tmp, file, ec);
      if (!ok || ec)
        {
          fs::remove(tmp, ec);
          throw OutputError("Cannot write the " + what + " '" + file + "'");
        }
    }

    const char magic[8] = {'S', 'Z', 'D', 'E', 'M', 'C', 'P', '1'};
    // 2: the Lees-Edwards shear rate and switch are part of the engine state
    const std::uint32_t format_version = 2;
  } // namespace

  void write_snapshot(const Engine &engine, const std::string &file)
  {
    const Particles &p = engine.particles();
    const std::size_t n = p.size();
    const std::string tmp = file + ".tmp";
    const hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT,
                              H5P_DEFAULT);
    if (f < 0)
      throw OutputError("Cannot create the snapshot '" + tmp + "'");
    bool ok = true;
    const auto vec = [&](const char *name, const std::vector<Vec3> &a,
                         const char *units) {
      dataset(f, name, n > 0 ? &a[0].x : nullptr, n, 3, units, ok);
    };
    vec("position", p.x, "m");
    vec("velocity", p.v, "m/s");
    vec("angular_velocity", p.w, "1/s");
    vec("force", p.f, "N");
    dataset(f, "radius", p.radius.data(), n, 1, "m", ok);
    std::vector<std::int64_t> ints(n);
    const auto integers = [&](const char *name, const auto &a) {
      for (std::size_t i = 0; i < n; ++i)
        ints[i] = static_cast<std::int64_t>(a[i]);
      typed_dataset(f, name, ints.data(), n, 1, "1", ok);
    };
    integers("id", p.id);
    integers("material", p.material);
    integers("group", p.group);
    const double t = engine.time();
    attribute(f, "time", &t, 1, ok);
    const double box[4] = {engine.box().length.x, engine.box().length.y,
                           engine.box().length.z, engine.box().offset};
    attribute(f, "box_and_offset", box, 4, ok);
    close_and_commit(f, tmp, file, ok, "snapshot");
  }

  void write_xdmf(const std::vector<SnapshotRecord> &snapshots,
                  const std::string &file)
  {
    std::ostringstream x;
    x << std::setprecision(17);
    x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"2.0\">\n <Domain>\n"
      << "  <Grid Name=\"spheres\" GridType=\"Collection\" "
         "CollectionType=\"Temporal\">\n";
    for (const auto &s : snapshots)
      {
        const auto item = [&](const std::string &name, const int cols) {
          const bool integer =
            name == "id" || name == "material" || name == "group";
          std::ostringstream o;
          o << "     <DataItem Dimensions=\"" << s.n
            << (cols > 1 ? " 3" : "") << "\" NumberType=\""
            << (integer ? "Int" : "Float")
            << "\" Precision=\"8\" Format=\"HDF\">"
            << s.file << ":/" << name << "</DataItem>\n";
          return o.str();
        };
        x << "   <Grid Name=\"state\" GridType=\"Uniform\">\n"
          << "    <Time Value=\"" << s.time << "\"/>\n"
          << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\""
          << s.n << "\"/>\n"
          << "    <Geometry GeometryType=\"XYZ\">\n"
          << item("position", 3) << "    </Geometry>\n";
        for (const std::string v : {"velocity", "angular_velocity", "force"})
          x << "    <Attribute Name=\"" << v
            << "\" AttributeType=\"Vector\" Center=\"Node\">\n"
            << item(v, 3) << "    </Attribute>\n";
        for (const std::string v : {"radius", "id", "material", "group"})
          x << "    <Attribute Name=\"" << v
            << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
            << item(v, 1) << "    </Attribute>\n";
        x << "   </Grid>\n";
      }
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    write_file_atomically(file, x.str());
  }

  std::vector<SnapshotRecord> earlier_snapshots(const std::string &dir,
                                                const std::uint64_t before_step,
                                                const bool remove_later)
  {
    std::vector<std::pair<std::uint64_t, SnapshotRecord>> found;
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      return {};
    for (const auto &entry : fs::directory_iterator(dir, ec))
      {
        const std::string name = entry.path().filename().string();
        // snapshot_NNNNNNNNN.h5
        if (name.size() != 21 || name.compare(0, 9, "snapshot_") != 0 ||
            name.compare(18, 3, ".h5") != 0 ||
            name.find_first_not_of("0123456789", 9) != 18)
          continue;
        const std::uint64_t step = std::stoull(name.substr(9, 9));
        bool keep = step < before_step;
        SnapshotRecord r{name, 0., 0};
        if (keep)
          {
            // its time and size, as the interrupted run recorded them
            H5E_BEGIN_TRY
              {
                const hid_t f = H5Fopen(entry.path().c_str(), H5F_ACC_RDONLY,
                                        H5P_DEFAULT);
                int rank = 0;
                hsize_t dims[2] = {0, 0};
                keep = f >= 0 &&
                       H5LTget_attribute_double(f, "/", "time", &r.time) >= 0 &&
                       H5LTget_dataset_ndims(f, "radius", &rank) >= 0 &&
                       rank == 1 &&
                       H5LTget_dataset_info(f, "radius", dims, nullptr,
                                            nullptr) >= 0;
                r.n = dims[0];
                if (f >= 0)
                  H5Fclose(f);
              }
            H5E_END_TRY;
          }
        if (keep)
          found.emplace_back(step, r);
        else if (remove_later)
          fs::remove(entry.path(), ec);
      }
    std::sort(found.begin(), found.end(),
              [](const auto &a, const auto &b) { return a.first < b.first; });
    std::vector<SnapshotRecord> records;
    for (const auto &f : found)
      records.push_back(f.second);
    return records;
  }

  SeriesFile::~SeriesFile()
  {
    if (out)
      std::fclose(out);
  }

  void SeriesFile::open(const std::string &file, const std::string &text)
  {
    if (out)
      std::fclose(out);
    name = file;
    out = std::fopen(file.c_str(), "wb");
    if (!out)
      throw OutputError("Cannot create the time series '" + file + "'");
    append(text);
  }

  void SeriesFile::append(const std::string &row)
  {
    if (!out ||
        std::fwrite(row.data(), 1, row.size(), out) != row.size() ||
        std::fflush(out) != 0)
      throw OutputError("Cannot write the time series '" + name + "'");
  }

  void SeriesFile::close()
  {
    if (!out)
      return;
    bool ok = std::fflush(out) == 0;
    ok = (::fsync(::fileno(out)) == 0) && ok;
    ok = (std::fclose(out) == 0) && ok;
    out = nullptr;
    if (!ok)
      throw OutputError("Cannot write the time series '" + name + "'");
  }

  void write_grid_fields(const std::vector<GridField> &fields,
                         const std::string &dir, const std::string &stem,
                         const double unit,
                         const std::vector<GridBlock> &blocks)
  {
    if (fields.empty())
      throw std::invalid_argument("write_grid_fields: no fields");
    const Grid2 &g = fields.front().grid;
    const std::size_t nodes = static_cast<std::size_t>(g.nx) * g.ny;
    const auto check_grid = [&](const GridField &f) {
      if (f.grid.nx != g.nx || f.grid.ny != g.ny || f.grid.x0 != g.x0 ||
          f.grid.y0 != g.y0 || f.grid.h != g.h ||
          f.grid.value.size() != nodes || f.grid.valid.size() != nodes)
        throw std::invalid_argument("write_grid_fields: the grid of '" +
                                    f.name + "' differs");
    };
    for (const auto &f : fields)
      check_grid(f);
    for (const auto &b : blocks)
      {
        if (b.fields.size() != blocks.front().fields.size())
          throw std::invalid_argument("write_grid_fields: the blocks hold "
                                      "different fields");
        for (std::size_t c = 0; c < b.fields.size(); ++c)
          {
            if (b.fields[c].name != blocks.front().fields[c].name)
              throw std::invalid_argument("write_grid_fields: the blocks "
                                          "hold different fields");
            check_grid(b.fields[c]);
          }
      }
    // a grid's values, its invalid nodes as NaN, appended to v
    const auto append_values = [](const Grid2 &grid, std::vector<double> &v) {
      for (std::size_t k = 0; k < grid.value.size(); ++k)
        v.push_back(grid.valid[k] ? grid.value[k] : std::nan(""));
    };
    const std::string file = dir + "/" + stem + ".h5", tmp = file + ".tmp";
    const hid_t h = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT,
                              H5P_DEFAULT);
    if (h < 0)
      throw OutputError("Cannot create the field file '" + tmp + "'");
    bool ok = true;
    std::vector<double> v;
    for (const auto &f : fields)
      {
        v.clear();
        append_values(f.grid, v);
        // the fields are scaled to dimensionless ratios (fields.csv)
        dataset(h, f.name.c_str(), v.data(), g.ny, g.nx, "1", ok);
      }
    // the node coordinates, by the same expressions as the nodes' own
    // (Grid2::x, Grid2::y), so that they equal a table's written from them
    std::vector<double> xs(g.nx), ys(g.ny);
    for (unsigned int i = 0; i < g.nx; ++i)
      xs[i] = g.x(i) / unit;
    for (unsigned int j = 0; j < g.ny; ++j)
      ys[j] = g.y(j) / unit;
    dataset(h, "x", xs.data(), g.nx, 1, "1", ok);
    dataset(h, "y", ys.data(), g.ny, 1, "1", ok);
    if (!blocks.empty())
      {
        const hid_t group =
          H5Gcreate2(h, "blocks", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        ok = ok && group >= 0;
        const hsize_t dims[3] = {blocks.size(), g.ny, g.nx};
        for (std::size_t c = 0; ok && c < blocks.front().fields.size(); ++c)
          {
            v.clear();
            for (const auto &b : blocks)
              append_values(b.fields[c].grid, v);
            const std::string &name = blocks.front().fields[c].name;
            ok = H5LTmake_dataset(group, name.c_str(), 3, dims,
                                  H5T_NATIVE_DOUBLE, v.data()) >= 0 &&
                 H5LTset_attribute_string(group, name.c_str(), "units", "1") >= 0;
          }
        std::vector<std::int64_t> counts;
        for (const auto &b : blocks)
          counts.push_back(static_cast<std::int64_t>(b.snapshots));
        typed_dataset(group, "snapshots", counts.data(), counts.size(), 1, "1",
                      ok);
        if (group >= 0)
          ok = (H5Gclose(group) >= 0) && ok;
      }
    const double origin[2] = {g.x0 / unit, g.y0 / unit}, spacing = g.h / unit;
    attribute(h, "origin_xy", origin, 2, ok);
    attribute(h, "spacing", &spacing, 1, ok);
    ok = ok &&
         H5LTset_attribute_string(
           h, "/", "layout",
           "NAME[j][i] at (x[i], y[j]), node j nx + i (x fastest); "
           "blocks/NAME[b][j][i] the same node in block b") >= 0;
    close_and_commit(h, tmp, file, ok, "field file");
    std::ostringstream x;
    x << std::setprecision(17);
    // 2DCoRectMesh: dimensions, origin and spacing slowest index first (y, x)
    x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"2.0\">\n <Domain>\n"
      << "  <Grid Name=\"fields\" GridType=\"Uniform\">\n"
      << "   <Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << g.ny
      << ' ' << g.nx << "\"/>\n"
      << "   <Geometry GeometryType=\"ORIGIN_DXDY\">\n"
      << "    <DataItem Dimensions=\"2\" NumberType=\"Float\" "
         "Precision=\"8\" Format=\"XML\">"
      << origin[1] << ' ' << origin[0] << "</DataItem>\n"
      << "    <DataItem Dimensions=\"2\" NumberType=\"Float\" "
         "Precision=\"8\" Format=\"XML\">"
      << spacing << ' ' << spacing << "</DataItem>\n   </Geometry>\n";
    for (const auto &f : fields)
      x << "   <Attribute Name=\"" << f.name
        << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "    <DataItem Dimensions=\"" << g.ny << ' ' << g.nx
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
        << stem << ".h5:/" << f.name << "</DataItem>\n   </Attribute>\n";
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    write_file_atomically(dir + "/" + stem + ".xdmf", x.str());
  }

  void write_checkpoint(const Engine &engine,
                        const std::uint64_t parameter_hash,
                        const std::string &driver_state,
                        const std::string &file)
  {
    std::string out(magic, 8);
    const auto put = [&out](const auto &v) {
      out.append(reinterpret_cast<const char *>(&v), sizeof(v));
    };
    put(format_version);
    put(static_cast<std::uint64_t>(engine.particles().size()));
    put(parameter_hash);
    std::string payload;
    engine.serialize(payload);
    put(static_cast<std::uint64_t>(payload.size()));
    out += payload;
    put(static_cast<std::uint64_t>(driver_state.size()));
    out += driver_state;
    put(fnv1a_bytes(out.data(), out.size()));
    write_file_atomically(file, out);
  }

  std::string read_checkpoint(Engine &engine,
                              const std::uint64_t parameter_hash,
                              const std::string &file)
  {
    std::ifstream in(file, std::ios::binary);
    if (!in)
      throw CheckpointError("Cannot open the checkpoint '" + file +
                            "'. Fix: 'Restart file' in subsection 'Output' "
                            "must name an existing checkpoint.");
    const std::string data((std::istreambuf_iterator<char>(in)),
                           std::istreambuf_iterator<char>());
    const std::string fix =
      " Fix: restart from an intact checkpoint of this parameter file, or "
      "clear 'Restart file' in subsection 'Output' for a fresh start.";
    if (data.size() < 8 + 4 + 8 * 5 || std::memcmp(data.data(), magic, 8))
      throw CheckpointError("'" + file +
                            "' is not a shearzone DEM checkpoint (wrong "
                            "magic number or too short)." + fix);
    std::uint64_t stored;
    std::memcpy(&stored, data.data() + data.size() - 8, 8);
    if (stored != fnv1a_bytes(data.data(), data.size() - 8))
      throw CheckpointError("The checkpoint '" + file +
                            "' is corrupt (checksum mismatch)." + fix);
    std::size_t pos = 8;
    const auto get = [&](auto &v) {
      std::memcpy(&v, data.data() + pos, sizeof(v));
      pos += sizeof(v);
    };
    std::uint32_t version;
    std::uint64_t n, hash, size;
    get(version);
    get(n);
    get(hash);
    if (version != format_version)
      throw CheckpointError("The checkpoint '" + file + "' has format " +
                            std::to_string(version) + ", this build reads " +
                            std::to_string(format_version) + "." + fix);
    if (n != engine.particles().size())
      throw CheckpointError("The checkpoint '" + file + "' holds " +
                            std::to_string(n) + " spheres, the parameters " +
                            "make " +
                            std::to_string(engine.particles().size()) + "." +
                            fix);
    if (hash != parameter_hash)
      throw CheckpointError(
        "The checkpoint '" + file +
        "' was written with other physics parameters (parameter hash "
        "differs): only End time, Threads and Output may change on "
        "restart." +
        fix);
    get(size);
    if (pos + size + 16 > data.size())
      throw CheckpointError("The checkpoint '" + file + "' is truncated." +
                            fix);
    const std::string payload = data.substr(pos, size);
    std::size_t ppos = 0;
    try
      {
        engine.deserialize(payload, ppos);
      }
    catch (const std::exception &e)
      {
        throw CheckpointError("The checkpoint '" + file +
                              "' does not fit: " + e.what() + "." + fix);
      }
    if (ppos != payload.size())
      throw CheckpointError("The checkpoint '" + file +
                            "' has trailing engine data." + fix);
    pos += size;
    get(size);
    if (pos + size + 8 != data.size())
      throw CheckpointError("The checkpoint '" + file +
                            "' has an inconsistent length." + fix);
    return data.substr(pos, size);
  }

  void write_lammps(const Engine &engine, const std::string &dir,
                    const std::uint64_t steps,
                    const std::uint64_t dump_interval)
  {
    const ContactModel &m = engine.model();
    const ContactParameters &cp = m.parameters();
    const Particles &p = engine.particles();
    const Box &box = engine.box();
    if (cp.normal_law != NormalLaw::linear)
      throw InputError("The LAMMPS export covers the linear law "
                       "(gran/hooke/history) only. Fix: 'set Normal law = "
                       "linear' in subsection 'Contact'.");
    // gamma_n: constant, or from the restitution if every pair has the
    // same effective mass
    double gamma_n = m.gamma_n;
    if (cp.damping == DampingMode::restitution)
      {
        double m0 = p.mass[0];
        for (const double mi : p.mass)
          if (mi != m0)
            throw InputError(
              "LAMMPS's gran/hooke/history has one damping rate gamma_n for "
              "all pairs; per-pair restitution of polydisperse spheres "
              "cannot be exported. Fix: 'set Damping = constant rate' with "
              "'Normal damping rate' in subsection 'Contact'.");
        gamma_n = m.damping_factor * std::sqrt(m.kn / (0.5 * m0));
      }
    for (const double mu : cp.friction)
      if (mu != cp.friction[0])
        throw InputError("gran/hooke/history has one friction coefficient. "
                         "Fix: one material (Particles/Materials = single).");
    for (const auto g : p.group)
      if (g != 0)
        throw InputError("The LAMMPS export does not cover walls. Fix: "
                         "'set Walls = none' in subsection 'Box'.");
    if (!(box.periodic[0] && box.periodic[1] && box.periodic[2]))
      throw InputError("The LAMMPS export needs a periodic box.");
    fs::create_directories(dir);
    write_file_atomically(
      dir + "/system.data",
      periodic_data_file(engine,
                         static_cast<unsigned int>(cp.friction.size()), true));

    std::ostringstream s;
    s << std::setprecision(17);
    const double gamma_t = m.ct_ratio * gamma_n;
    s << "# The shearzone DEM system: the same spheres, contact law "
         "(gran/hooke/history),\n# integrator (nve/sphere), time step and "
         "neighbour skin.\n"
      << "units si\natom_style sphere\natom_modify map array\n"
      << "boundary p p p\ncomm_modify vel yes\n"
      << "read_data system.data\n"
      << "pair_style gran/hooke/history " << m.kn << ' ' << m.kt_ratio * m.kn
      << ' ' << gamma_n << ' ' << gamma_t << ' ' << cp.friction[0] << " 1\n"
      << "pair_coeff * *\n"
      << "neighbor " << engine.parameters().skin << " bin\n"
      << "neigh_modify delay 0 every 1 check yes\n"
      << "fix integrate all nve/sphere\n";
    if (box.lees_edwards && box.shear_rate != 0.)
      s << "fix shear all deform 1 xy erate " << box.shear_rate
        << " remap v flip yes\n";
    s << "timestep " << engine.parameters().time_step << "\n"
      << "thermo " << std::max<std::uint64_t>(1, steps / 10) << "\n"
      << "dump state all custom "
      << (dump_interval == 0 ? std::max<std::uint64_t>(steps, 1) :
                               dump_interval)
      << " dump.txt id x y z vx vy vz omegax omegay omegaz fx fy fz\n"
      << "dump_modify state sort id format float %.17g\n"
      << "run " << steps << "\n";
    write_file_atomically(dir + "/in.lammps", s.str());
  }
} // namespace shearzone::particles
