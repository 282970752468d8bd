// libFuzzer target for the OBJ parser (ext/shapes/mesh.cpp): any bytes must either parse
// into a consistent mesh or throw ObjError (a one-line message at a line of the file).
// Anything else -- a crash, an AddressSanitizer or UndefinedBehaviorSanitizer report, another
// exception, an index past the arrays -- is a bug. Built and run by tests/fuzz/run.sh.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "shapes/mesh.h"

static void check(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "obj_fuzzer: inconsistent mesh: %s\n", what);
        std::abort();
    }
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    try {
        rt::Mesh m = rt::parse_obj(text, "fuzz.obj");
        if (m.normal_index.empty() && m.normals.empty()) rt::generate_smooth_normals(m);
        size_t nv = m.vertex_count(), nt = m.triangle_count();
        check(nt > 0 && m.triangles.size() == 3 * nt, "triangle count");
        for (uint32_t v : m.triangles) check(v < nv, "vertex index");
        size_t nn = m.normals.size() / 3, ntc = m.texcoords.size() / 2;
        check(m.normal_index.empty() || m.normal_index.size() == m.triangles.size(), "normal index count");
        for (uint32_t n : m.normal_index) check(n == rt::kNoIndex || n < nn, "normal index");
        check(m.texcoord_index.empty() || m.texcoord_index.size() == m.triangles.size(), "texcoord index count");
        for (uint32_t t : m.texcoord_index) check(t == rt::kNoIndex || t < ntc, "texcoord index");
        // What a MeshShape does to it: renumbering the normals keeps every corner's value.
        rt::Mesh ordered = m;
        rt::order_normals_by_use(ordered);
        check(ordered.normals.size() == m.normals.size() && ordered.normal_index.size() == m.normal_index.size(),
              "ordered normal counts");
        for (size_t k = 0; k < m.normal_index.size(); ++k) {
            uint32_t a = m.normal_index[k], b = ordered.normal_index[k];
            check((a == rt::kNoIndex) == (b == rt::kNoIndex), "ordered normal index");
            if (a != rt::kNoIndex)
                for (int c = 0; c < 3; ++c)
                    check(std::memcmp(&m.normals[3 * (size_t)a + c], &ordered.normals[3 * (size_t)b + c],
                                      sizeof(float)) == 0,
                          "ordered normal value");
        }
    } catch (const rt::ObjError& e) {
        check(e.line >= 1, "error line");
        // The message becomes a Python str and one line of a terminal: printable ASCII
        // only (file bytes are quoted as \xNN), and short (a token, not the file).
        std::string msg = e.what();
        for (unsigned char ch : msg) check(ch >= 0x20 && ch < 0x7f, "printable ASCII message");
        check(msg.size() < 400, "short message");
    }
    return 0;
}
