// OpenVDB files (.vdb) as dense grids: the density of gr.medium{density = 'file.vdb'} and the
// data of gr.volume(name, 'file.vdb', ...) (gr-api.md section 4; docs/media.md). The reader
// picks one float or double grid and copies its values over the bounding box of its active
// voxels into a dense array (x fastest), which raytracer/scene/grids.py checks and hands to
// the existing grid code (media/grid.h, media/volume.h) like any other grid. The writer is
// for scripts and tests. vdb_file.cpp is the only file that includes OpenVDB's headers.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rt {

// A file that cannot be used: the message is one line, without the file's name (the
// caller's message names it).
struct VdbError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// What the reader found, before the values are copied.
struct VdbGridInfo {
    std::string name;                         // the grid's name in the file (unique: "density[1]" for a second one)
    bool is_double = false;                   // a double grid (else float)
    int nx = 0, ny = 0, nz = 0;               // the active voxels' bounding box, in voxels
    std::array<int32_t, 3> first{};           // index coordinates of its first voxel (the box's minimum)
    std::array<double, 3> voxel_size{};       // world units a voxel along x, y, z
    std::array<double, 16> index_to_world{};  // row-major 4x4: world = M (i, j, k, 1)
    double background = 0;                    // the value of the inactive voxels outside the active ones
};

// Reads the grid `name` of the .vdb file at `path` (empty: the float or double grid named
// "density" if there is one, else the file's first float or double grid).
// Refuses a box of more than max_values voxels before allocating it. `buffer` is called
// once with the grid's info and returns where its nx * ny * nz values go (float, or double
// for a double grid), x fastest then y then z: value (i, j, k) is the grid's value at index
// coordinates first + (i, j, k), active or not (the background where nothing is stored).
VdbGridInfo read_vdb(const std::string& path, const std::string& name, int64_t max_values,
                     const std::function<void*(const VdbGridInfo&)>& buffer);

// One grid to write. kind: "float", "double" or "int32" (values of that type), or "vec3s"
// (three floats a voxel). inactive (nx * ny * nz bytes, or null): nonzero where the voxel
// is left inactive at the background; every other voxel is active with its value.
struct VdbGridData {
    std::string name, kind;
    int nx = 0, ny = 0, nz = 0;
    const void* values = nullptr;  // x fastest
    const uint8_t* inactive = nullptr;
    double background = 0;
};

// Writes the grids into a new .vdb file, each with the linear transform of voxel size
// voxel_size and its first voxel at index coordinates `first` (identical values of a whole
// leaf are pruned into a tile, as OpenVDB's own tools store them).
void write_vdb(const std::string& path, const std::vector<VdbGridData>& grids, std::array<double, 3> voxel_size,
               std::array<int32_t, 3> first);

// One float grid whose active voxels are the box lo..hi (inclusive) at `value`, stored as
// OpenVDB's sparse fill stores it (tiles where whole nodes are inside): a huge box in a
// small file, for tests.
void write_vdb_box(const std::string& path, const std::string& name, std::array<int32_t, 3> lo,
                   std::array<int32_t, 3> hi, float value);

}  // namespace rt
