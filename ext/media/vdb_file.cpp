// The only file that includes OpenVDB (Debian's libopenvdb-dev 10): reading one float or
// double grid of a .vdb file into a dense array over its active voxels, and writing grids
// (media/vdb_file.h).
#include "media/vdb_file.h"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <memory>

namespace rt {

namespace {

// The first 8 bytes of every .vdb file: OPENVDB_MAGIC (0x56444220, "VDB "), an int64, little-endian.
void check_magic(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw VdbError("cannot be opened");
    unsigned char head[8] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    if (in.gcount() != (std::streamsize)sizeof head || std::memcmp(head, magic, sizeof head) != 0)
        throw VdbError("not an OpenVDB file (no VDB magic number)");
}

// An exception's text for a one-line message: printable ASCII, runs of spaces as one, at
// most 160 characters (a damaged file's names can be anything).
std::string one_line(const std::string& text) {
    std::string s;
    for (char c : text) {
        const char p = (c >= 0x20 && c < 0x7f) ? c : ' ';
        if (p == ' ' && (s.empty() || s.back() == ' ')) continue;
        s += p;
        if (s.size() >= 160) return s + "...";
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

bool is_scalar(const openvdb::GridBase& g) { return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>(); }

// An exception of the caller's buffer(), passed through unchanged (a MemoryError stays one).
struct BufferFailed {
    std::exception_ptr error;
};

void* call(const std::function<void*(const VdbGridInfo&)>& buffer, const VdbGridInfo& info) {
    try {
        return buffer(info);
    } catch (...) {
        throw BufferFailed{std::current_exception()};
    }
}

struct Entry {
    std::string name;
    openvdb::GridBase::Ptr grid;
};

// "density (float), vel (vec3s)": the file's grids for a message, the first eight.
std::string listing(const std::vector<Entry>& grids) {
    std::string s;
    for (size_t i = 0; i < grids.size() && i < 8; ++i)
        s += (i ? ", " : "") + grids[i].name + " (" + grids[i].grid->valueType() + ")";
    if (grids.size() > 8) s += ", ... (" + std::to_string(grids.size()) + " grids)";
    return s;
}

// The box's voxels along each axis and in all, in int64 (a box may span all of int32).
std::array<int64_t, 3> extent(const openvdb::Coord& lo, const openvdb::Coord& hi) {
    return {(int64_t)hi.x() - lo.x() + 1, (int64_t)hi.y() - lo.y() + 1, (int64_t)hi.z() - lo.z() + 1};
}

void check_size(const std::string& name, const std::array<int64_t, 3>& n, int64_t max_values) {
    // Each side is at most 2^32, so a product of two fits in int64; compare before the third.
    const int64_t xy = n[0] * n[1];
    if (xy > max_values || (n[2] > 0 && xy > max_values / n[2]))
        throw VdbError("grid '" + name + "': at most " + std::to_string(max_values) + " values expected, got " +
                       std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]) +
                       " (its active voxels' bounding box)");
}

template <class GridT, class T>
void copy_dense(const GridT& grid, const openvdb::CoordBBox& box, T* out) {
    auto acc = grid.getConstAccessor();
    const openvdb::Coord lo = box.min(), hi = box.max();
    for (int64_t z = lo.z(); z <= hi.z(); ++z)
        for (int64_t y = lo.y(); y <= hi.y(); ++y)
            for (int64_t x = lo.x(); x <= hi.x(); ++x)
                *out++ = (T)acc.getValue(openvdb::Coord((int32_t)x, (int32_t)y, (int32_t)z));
}

const Entry& pick(const std::vector<Entry>& grids, const std::string& name) {
    if (grids.empty()) throw VdbError("holds no grids");
    if (!name.empty()) {
        for (const Entry& e : grids)
            if (e.name == name) {
                if (!is_scalar(*e.grid))
                    throw VdbError("grid '" + name + "' holds " + e.grid->valueType() +
                                   " values; a float or double grid expected");
                return e;
            }
        throw VdbError("no grid named '" + name + "' (its grids: " + listing(grids) + ")");
    }
    for (const Entry& e : grids)
        if (e.name == "density" && is_scalar(*e.grid)) return e;
    for (const Entry& e : grids)
        if (is_scalar(*e.grid)) return e;
    throw VdbError("no float or double grid (its grids: " + listing(grids) + ")");
}

VdbGridInfo read_picked(const std::vector<Entry>& grids, const std::string& name, int64_t max_values,
                        const std::function<void*(const VdbGridInfo&)>& buffer) {
    const Entry& e = pick(grids, name);
    const openvdb::GridBase& grid = *e.grid;
    const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
    if (box.empty()) throw VdbError("grid '" + e.name + "' has no active voxels");
    const auto n = extent(box.min(), box.max());
    check_size(e.name, n, max_values);

    VdbGridInfo info;
    info.name = e.name;
    info.is_double = grid.isType<openvdb::DoubleGrid>();
    info.nx = (int)n[0], info.ny = (int)n[1], info.nz = (int)n[2];
    info.first = {box.min().x(), box.min().y(), box.min().z()};
    const openvdb::Vec3d vs = grid.transform().voxelSize();
    info.voxel_size = {vs.x(), vs.y(), vs.z()};
    // OpenVDB's matrices act on row vectors (p M): the transpose is ours.
    const openvdb::Mat4d m = grid.transform().baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) info.index_to_world[(size_t)(4 * r + c)] = m(c, r);
    if (info.is_double) {
        const auto& g = static_cast<const openvdb::DoubleGrid&>(grid);
        info.background = g.background();
        copy_dense(g, box, static_cast<double*>(call(buffer, info)));
    } else {
        const auto& g = static_cast<const openvdb::FloatGrid&>(grid);
        info.background = g.background();
        copy_dense(g, box, static_cast<float*>(call(buffer, info)));
    }
    return info;
}

template <class GridT>
openvdb::GridBase::Ptr make_grid(const VdbGridData& d, const openvdb::math::Transform& xform,
                                 const std::array<int32_t, 3>& first) {
    using V = typename GridT::ValueType;
    const V* values = static_cast<const V*>(d.values);
    auto grid = GridT::create(V((typename openvdb::VecTraits<V>::ElementType)d.background));
    auto acc = grid->getAccessor();
    size_t idx = 0;
    for (int k = 0; k < d.nz; ++k)
        for (int j = 0; j < d.ny; ++j)
            for (int i = 0; i < d.nx; ++i, ++idx)
                if (!d.inactive || !d.inactive[idx])
                    acc.setValue(openvdb::Coord(first[0] + i, first[1] + j, first[2] + k), values[idx]);
    grid->tree().prune();
    grid->setName(d.name);
    grid->setTransform(xform.copy());
    return grid;
}

}  // namespace

VdbGridInfo read_vdb(const std::string& path, const std::string& name, int64_t max_values,
                     const std::function<void*(const VdbGridInfo&)>& buffer) {
    check_magic(path);
    openvdb::initialize();
    try {
        // OpenVDB's readers do not check their stream: past the end of a file cut short they
        // read on from a failed stream (garbage lengths: minutes of copying, gigabytes). A
        // stream that throws at the first read that fails stops them there. io::Stream
        // reads the grids in the file's order, all of them, in full (no delayed loading).
        std::ifstream in(path, std::ios::binary);
        in.exceptions(std::ios::failbit | std::ios::badbit);
        openvdb::io::Stream stream(in, false);
        // A name's second grid is "name[1]", as OpenVDB names it.
        std::vector<Entry> grids;
        std::map<std::string, int> seen;
        const openvdb::GridPtrVecPtr all = stream.getGrids();
        for (const openvdb::GridBase::Ptr& grid : *all) {
            const int n = seen[grid->getName()]++;
            grids.push_back({n ? grid->getName() + "[" + std::to_string(n) + "]" : grid->getName(), grid});
        }
        return read_picked(grids, name, max_values, buffer);
    } catch (const BufferFailed& f) {
        std::rethrow_exception(f.error);
    } catch (const VdbError&) {
        throw;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::ios_base::failure&) {
        throw VdbError("cannot be read as OpenVDB: it ends too soon (cut short or damaged)");
    } catch (const std::exception& e) {  // openvdb::Exception
        throw VdbError("cannot be read as OpenVDB (" + one_line(e.what()) + ")");
    }
}

void write_vdb(const std::string& path, const std::vector<VdbGridData>& grids, std::array<double, 3> voxel_size,
               std::array<int32_t, 3> first) {
    openvdb::initialize();
    openvdb::math::Mat4d scale = openvdb::math::Mat4d::identity();
    scale.preScale(openvdb::Vec3d(voxel_size[0], voxel_size[1], voxel_size[2]));
    const auto xform = openvdb::math::Transform::createLinearTransform(scale);
    openvdb::GridPtrVec out;
    for (const VdbGridData& d : grids) {
        if (d.kind == "float")
            out.push_back(make_grid<openvdb::FloatGrid>(d, *xform, first));
        else if (d.kind == "double")
            out.push_back(make_grid<openvdb::DoubleGrid>(d, *xform, first));
        else if (d.kind == "int32")
            out.push_back(make_grid<openvdb::Int32Grid>(d, *xform, first));
        else if (d.kind == "vec3s")
            out.push_back(make_grid<openvdb::Vec3SGrid>(d, *xform, first));
        else
            throw VdbError("grid kind '" + d.kind + "': float, double, int32 or vec3s expected");
    }
    try {
        openvdb::io::File file(path);
        file.write(out);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw VdbError(std::string("cannot be written (") + e.what() + ")");
    }
}

void write_vdb_box(const std::string& path, const std::string& name, std::array<int32_t, 3> lo,
                   std::array<int32_t, 3> hi, float value) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->sparseFill(openvdb::CoordBBox(openvdb::Coord(lo[0], lo[1], lo[2]), openvdb::Coord(hi[0], hi[1], hi[2])),
                     value, true);
    grid->setName(name);
    try {
        openvdb::io::File file(path);
        file.write({grid});
        file.close();
    } catch (const openvdb::Exception& e) {
        throw VdbError(std::string("cannot be written (") + e.what() + ")");
    }
}

}  // namespace rt
