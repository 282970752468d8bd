// Wavefront OBJ parser: v, vt, vn, f (a, a/t, a//n, a/t/n; 1-based or negative
// relative indices; polygons fan-triangulated). Other statements are tolerated.
// Hand-written over one buffer because a million-triangle file must parse in a
// fraction of a second; std::from_chars does the number conversion.
#include "shapes/mesh.h"

#include <charconv>
#include <cstdio>
#include <cstring>

namespace rt {
namespace {

struct Cursor {
    const char* p;
    const char* end;
    void skip_blanks() {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    }
    bool at_line_end() const { return p >= end || *p == '\n' || *p == '#'; }
};

// A token of the file as a message quotes it: at most kTokenChars bytes, and every byte that
// is not printable ASCII written as \xNN. The message becomes a Python str (which must be
// valid UTF-8: a Latin-1 or binary file gave a UnicodeDecodeError traceback, found by
// tests/fuzz) and one terminal line (no control characters); and a message never quotes
// more of a file than a short token.
constexpr size_t kTokenChars = 16;

std::string quote(const char* begin, const char* end) {
    static const char hex[] = "0123456789abcdef";
    std::string out;
    for (const char* q = begin; q < end && q < begin + kTokenChars; ++q) {
        unsigned char ch = (unsigned char)*q;
        if (ch >= 0x20 && ch < 0x7f) {
            out += (char)ch;
        } else {
            out += "\\x";
            out += hex[ch >> 4];
            out += hex[ch & 15];
        }
    }
    if (end - begin > (std::ptrdiff_t)kTokenChars) out += "...";
    return out;
}

struct Parser {
    std::string name;
    long line = 1;
    Mesh mesh;
    bool polygons = false;
    size_t nv = 0, nvt = 0, nvn = 0;
    // Positive indices may refer to data defined later in the file; they are checked
    // once the whole file is read. This remembers the first face that needs that check.
    long first_forward_line = 0;
    long long max_v = 0, max_vt = 0, max_vn = 0;
    long max_v_line = 0, max_vt_line = 0, max_vn_line = 0;

    [[noreturn]] void fail(const std::string& what) { throw ObjError(name, line, what); }

    double number(Cursor& c, const char* what) {
        c.skip_blanks();
        if (c.at_line_end()) fail(std::string("expected a number for ") + what + ", got the end of the line");
        double value = 0;
        const char* start = c.p;
        if (*start == '+') ++start;  // from_chars does not take a leading '+'
        auto res = std::from_chars(start, c.end, value);
        if (res.ec != std::errc() || (res.ptr < c.end && !std::strchr(" \t\r\n#", *res.ptr))) {
            const char* q = c.p;
            while (q < c.end && !std::strchr(" \t\r\n", *q)) ++q;
            fail(std::string("expected a number for ") + what + ", got '" + quote(c.p, q) + "'");
        }
        if (!std::isfinite(value) || !std::isfinite((float)value))
            fail(std::string("expected a finite number within single-precision range for ") + what + ", got '" +
                 quote(c.p, res.ptr) + "'");
        c.p = res.ptr;
        return value;
    }

    // Resolves one OBJ index (1-based or negative) against `count` entries seen so far.
    uint32_t resolve(long long idx, size_t count, const char* kind, long long& max_seen, long& max_line) {
        if (idx == 0) fail(std::string("face ") + kind + " index 0 is not valid (OBJ indices start at 1)");
        if (idx < 0) {
            long long r = (long long)count + idx;
            if (r < 0)
                fail(std::string("face ") + kind + " index " + std::to_string(idx) + " out of range: only " +
                     std::to_string(count) + " defined before this line");
            return (uint32_t)r;
        }
        if (idx > max_seen) {
            max_seen = idx;
            max_line = line;
        }
        return (uint32_t)(idx - 1);
    }

    void parse_face(Cursor& c) {
        uint32_t v[64], t[64], n[64];
        std::vector<uint32_t> vv, tt, nn;  // only for polygons with more than 64 corners
        int count = 0;
        bool big = false;
        while (true) {
            c.skip_blanks();
            if (c.at_line_end()) break;
            long long iv = 0, it = 0, in = 0;
            auto r = std::from_chars(c.p, c.end, iv);
            if (r.ec != std::errc()) {
                const char* q = c.p;
                while (q < c.end && !std::strchr(" \t\r\n", *q)) ++q;
                fail("expected a face corner 'v', 'v/t', 'v//n' or 'v/t/n', got '" + quote(c.p, q) + "'");
            }
            c.p = r.ptr;
            uint32_t cv = resolve(iv, nv, "vertex", max_v, max_v_line), ct = kNoIndex, cn = kNoIndex;
            if (c.p < c.end && *c.p == '/') {
                ++c.p;
                if (c.p < c.end && *c.p != '/') {
                    r = std::from_chars(c.p, c.end, it);
                    if (r.ec != std::errc()) fail("expected a texture index after '/'");
                    c.p = r.ptr;
                    ct = resolve(it, nvt, "texture", max_vt, max_vt_line);
                }
                if (c.p < c.end && *c.p == '/') {
                    ++c.p;
                    r = std::from_chars(c.p, c.end, in);
                    if (r.ec != std::errc()) fail("expected a normal index after '//'");
                    c.p = r.ptr;
                    cn = resolve(in, nvn, "normal", max_vn, max_vn_line);
                }
            }
            if (c.p < c.end && !std::strchr(" \t\r\n#", *c.p))
                fail("unexpected character '" + quote(c.p, c.p + 1) + "' in a face corner");
            if (count == 64 && !big) {
                big = true;
                vv.assign(v, v + 64);
                tt.assign(t, t + 64);
                nn.assign(n, n + 64);
            }
            if (big) {
                vv.push_back(cv);
                tt.push_back(ct);
                nn.push_back(cn);
            } else {
                v[count] = cv;
                t[count] = ct;
                n[count] = cn;
            }
            ++count;
        }
        if (count < 3) fail("a face needs at least 3 vertices, got " + std::to_string(count));
        const uint32_t* V = big ? vv.data() : v;
        const uint32_t* T = big ? tt.data() : t;
        const uint32_t* N = big ? nn.data() : n;
        // A face interpolates normals (or texture coordinates) only when every corner has
        // one; a face that gives them for some corners only is flat-shaded.
        bool all_n = true, all_t = true;
        for (int i = 0; i < count; ++i) {
            all_n &= N[i] != kNoIndex;
            all_t &= T[i] != kNoIndex;
        }
        if (polygons) {
            mesh.polygon_sizes.push_back((uint32_t)count);
            mesh.polygon_lines.push_back((uint32_t)line);
        }
        for (int i = 1; i + 1 < count; ++i) {  // fan from corner 0
            int k[3] = {0, i, i + 1};
            for (int j : k) {
                mesh.triangles.push_back(V[j]);
                mesh.normal_index.push_back(all_n ? N[j] : kNoIndex);
                mesh.texcoord_index.push_back(all_t ? T[j] : kNoIndex);
            }
        }
    }

    void run(const char* begin, const char* end) {
        Cursor c{begin, end};
        while (c.p < c.end) {
            c.skip_blanks();
            const char* kw = c.p;
            while (c.p < c.end && !std::strchr(" \t\r\n#", *c.p)) ++c.p;
            size_t len = c.p - kw;
            if (len == 1 && kw[0] == 'v') {
                for (int i = 0; i < 3; ++i) mesh.positions.push_back((float)number(c, "a vertex coordinate"));
                c.skip_blanks();
                if (!c.at_line_end()) number(c, "the vertex weight");  // optional w, ignored
                ++nv;
            } else if (len == 2 && kw[0] == 'v' && kw[1] == 'n') {
                for (int i = 0; i < 3; ++i) mesh.normals.push_back((float)number(c, "a normal component"));
                ++nvn;
            } else if (len == 2 && kw[0] == 'v' && kw[1] == 't') {
                mesh.texcoords.push_back((float)number(c, "a texture coordinate"));
                c.skip_blanks();
                mesh.texcoords.push_back(c.at_line_end() ? 0.0f : (float)number(c, "a texture coordinate"));
                ++nvt;
            } else if (len == 1 && kw[0] == 'f') {
                parse_face(c);
            }
            // Anything else (o, g, s, usemtl, mtllib, l, p, vp, comments) is tolerated.
            while (c.p < c.end && *c.p != '\n') ++c.p;
            if (c.p < c.end) {
                ++c.p;
                ++line;
            }
        }
        auto check = [&](long long mx, size_t count, long at, const char* kind, const char* plural) {
            if ((size_t)mx > count) {
                line = at;
                fail(std::string("face ") + kind + " index " + std::to_string(mx) + " out of range: the file has " +
                     std::to_string(count) + " " + plural);
            }
        };
        check(max_v, nv, max_v_line, "vertex", "vertices (v)");
        check(max_vt, nvt, max_vt_line, "texture", "texture coordinates (vt)");
        check(max_vn, nvn, max_vn_line, "normal", "normals (vn)");
        if (mesh.triangles.empty()) {
            line = 1;
            fail("the file has no faces");
        }
        bool any_n = false, any_t = false;
        for (uint32_t i : mesh.normal_index)
            if (i != kNoIndex) {
                any_n = true;
                break;
            }
        for (uint32_t i : mesh.texcoord_index)
            if (i != kNoIndex) {
                any_t = true;
                break;
            }
        if (!any_n) {
            mesh.normal_index.clear();
            mesh.normal_index.shrink_to_fit();
            mesh.normals.clear();
        }
        if (!any_t) {
            mesh.texcoord_index.clear();
            mesh.texcoord_index.shrink_to_fit();
        }
        for (size_t i = 0; i < nv; ++i)
            mesh.bounds.extend({mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]});
        mesh.positions.push_back(0.0f);  // padding for Embree's 16-byte vertex loads
    }
};

}  // namespace

Mesh parse_obj(const std::string& text, const std::string& name, bool polygons) {
    Parser p;
    p.name = name;
    p.polygons = polygons;
    p.mesh.path = name;
    p.run(text.data(), text.data() + text.size());
    return std::move(p.mesh);
}

Mesh load_obj(const std::string& path, bool polygons) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw std::runtime_error("cannot open OBJ file '" + path + "': " + std::strerror(errno));
    std::string text;
    std::fseek(f, 0, SEEK_END);
    long size = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    if (size > 0) {
        text.resize((size_t)size);
        size_t got = std::fread(text.data(), 1, (size_t)size, f);
        text.resize(got);
    }
    std::fclose(f);
    return parse_obj(text, path, polygons);
}

Mesh mesh_from_arrays(const double* pos, size_t nv, const int64_t* tri, size_t nt, const std::string& name) {
    if (nv == 0 || nt == 0) throw std::invalid_argument("a mesh needs at least one vertex and one triangle");
    Mesh m;
    m.path = name;
    m.positions.reserve(3 * nv + 1);
    for (size_t i = 0; i < 3 * nv; ++i) {
        if (!(std::fabs(pos[i]) <= 3.4028234663852886e38))
            throw std::invalid_argument("vertex " + std::to_string(i / 3) + ": coordinate outside single precision");
        m.positions.push_back((float)pos[i]);
    }
    m.triangles.reserve(3 * nt);
    for (size_t i = 0; i < 3 * nt; ++i) {
        if (tri[i] < 0 || (uint64_t)tri[i] >= nv)
            throw std::invalid_argument("triangle " + std::to_string(i / 3) + ": vertex index " +
                                        std::to_string(tri[i]) + " out of range 0.." + std::to_string(nv - 1));
        m.triangles.push_back((uint32_t)tri[i]);
    }
    for (size_t i = 0; i < nv; ++i)
        m.bounds.extend({m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]});
    m.positions.push_back(0.0f);  // padding for Embree's 16-byte vertex loads
    return m;
}

void generate_smooth_normals(Mesh& m) {
    size_t nv = m.vertex_count(), nt = m.triangle_count();
    std::vector<double> acc(3 * nv, 0.0);
    auto pos = [&](uint32_t k) { return Vec3(m.positions[3 * k], m.positions[3 * k + 1], m.positions[3 * k + 2]); };
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t* v = &m.triangles[3 * t];
        Vec3 p[3] = {pos(v[0]), pos(v[1]), pos(v[2])};
        Vec3 n = normalize(cross(p[1] - p[0], p[2] - p[0]));
        if (!(dot(n, n) > 0.5)) continue;  // degenerate: no direction to give
        for (int c = 0; c < 3; ++c) {
            Vec3 e1 = normalize(p[(c + 1) % 3] - p[c]), e2 = normalize(p[(c + 2) % 3] - p[c]);
            double angle = std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
            for (int a = 0; a < 3; ++a) acc[3 * v[c] + a] += angle * n[a];
        }
    }
    // The generated normals go after any `vn` of the file; faces that had theirs keep them.
    uint32_t base = (uint32_t)(m.normals.size() / 3);
    for (size_t k = 0; k < nv; ++k) {
        Vec3 n = normalize(Vec3(acc[3 * k], acc[3 * k + 1], acc[3 * k + 2]));
        m.normals.push_back((float)n.x);
        m.normals.push_back((float)n.y);
        m.normals.push_back((float)n.z);
    }
    if (m.normal_index.empty()) m.normal_index.assign(3 * nt, kNoIndex);
    for (size_t t = 0; t < nt; ++t) {
        if (m.normal_index[3 * t] != kNoIndex) continue;
        for (int c = 0; c < 3; ++c) m.normal_index[3 * t + c] = base + m.triangles[3 * t + c];
    }
}

void order_normals_by_use(Mesh& m) {
    size_t nn = m.normals.size() / 3;
    std::vector<uint32_t> renumber(nn, kNoIndex);
    uint32_t next = 0;
    for (uint32_t k : m.normal_index)
        if (k != kNoIndex && renumber[k] == kNoIndex) renumber[k] = next++;
    for (size_t k = 0; k < nn; ++k)
        if (renumber[k] == kNoIndex) renumber[k] = next++;
    std::vector<float> ordered(m.normals.size());
    for (size_t k = 0; k < nn; ++k)
        for (int a = 0; a < 3; ++a) ordered[3 * (size_t)renumber[k] + a] = m.normals[3 * k + a];
    m.normals.swap(ordered);
    for (uint32_t& k : m.normal_index)
        if (k != kNoIndex) k = renumber[k];
}

}  // namespace rt
