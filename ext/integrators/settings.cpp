// The render settings' schema and the integrators' settings from IntegratorOptions
// (settings.h). Adding a render setting: one entry below (and its field in IntegratorOptions
// if the core reads it), then the code that uses it (docs/architecture.md).
#include "integrators/settings.h"

#include "film/filter.h"

namespace rt {

RenderSetting& RenderSetting::at_least(double low, bool exclusive) {
    minimum = low;
    minimum_exclusive = exclusive;
    return *this;
}
RenderSetting& RenderSetting::at_most(double high) {
    maximum = high;
    return *this;
}
RenderSetting& RenderSetting::under(IntegratorKind kind, SettingValue value) {
    by[(int)kind] = std::move(value);
    return *this;
}
RenderSetting& RenderSetting::called(const std::string& n) {
    noun = n;
    return *this;
}
RenderSetting& RenderSetting::with_flag(const std::string& f) {
    flag = f;
    return *this;
}

namespace {

// A setting with the same default under every integrator, set by the flag of its name.
RenderSetting setting(const char* name, SettingType type, SettingValue value, const char* doc) {
    RenderSetting s{name, type, doc, {value, value, value, value, value, value}};
    s.flag = name;
    return s;
}

RenderSetting choice(const char* name, const char* choices, int64_t value, const char* doc) {
    RenderSetting s = setting(name, SettingType::Choice, value, doc);
    s.choices = choices;
    return s;
}

constexpr double kMaxSpp = 1 << 20;  // samples a pixel: a million
constexpr double kMaxDepth = 10000;  // bounces (Whitted's rays a chunk, the path tracer's roulette, end far sooner)

std::vector<RenderSetting> make_settings() {
    using T = SettingType;
    const WhittedSettings whitted;
    const PathSettings path;
    const PhotonSettings photon;
    RenderSetting filter =
        choice("filter", "FilterKind", (int64_t)FilterKind::Box, "reconstruction filter 'NAME[:RADIUS]'");
    filter.type = T::Filter;  // a name, then optionally a radius
    RenderSetting lens = setting("lens", T::Table, std::monostate{}, "the camera model and its lens");
    lens.flag = "";  // each field has its flag
    lens.fields = {
        choice("type", "LensType", (int64_t)LensType::Pinhole, "the camera model").with_flag("lens"),
        setting("aperture", T::Number, 0.0, "thin lens: lens diameter in scene units (0: a pinhole)")
            .at_least(0)
            .at_most(1e9)
            .called("a lens diameter"),
        setting("focal_distance", T::Number, std::monostate{},
                "thin lens: distance of the sharp plane; ortho: where the view is as wide as the pinhole's "
                "(default: the length of the view vector)")
            .at_least(0, true)
            .at_most(1e15)
            .called("a distance"),
        // The fisheye's default is Camera::half_fov's (cameras/camera.h): a half sphere.
        setting("fov", T::Number, 180.0, "fisheye: field of view across the image circle, degrees")
            .at_least(0, true)
            .at_most(360)
            .called("degrees"),
    };
    const RadiosityParams radiosity;
    RenderSetting rad = setting("radiosity", T::Table, std::monostate{}, "radiosity: the patch mesh and its solution");
    rad.flag = "";  // a scene's table (and RenderSettings.radiosity)
    rad.fields = {
        setting("patch_size", T::Number, std::monostate{},
                "radiosity: patch size in scene units (default: the diagonal of the scene's bounds / 12)")
            .at_least(0, true)
            .at_most(1e15)
            .called("a size")
            .with_flag(""),
        setting("tolerance", T::Number, radiosity.tolerance,
                "radiosity: shoot until the unshot power is below this share of the power emitted; elements "
                "split where the light differs from their interpolation by sqrt(tolerance) of the mean")
            .at_least(0, true)
            .at_most(1)
            .called("a fraction")
            .with_flag(""),
        setting("max_patches", T::Integer, (int64_t)radiosity.max_patches,
                "radiosity: the most elements adaptive subdivision may make")
            .at_least(1)
            .at_most(1e7)
            .with_flag(""),
    };
    // MLT's chains (integrators/mlt.h): a table set in the scene only (no flags; --spp
    // gives the mutations when the table does not).
    const MltSettings mlt_defaults;
    RenderSetting mlt = setting("mlt", T::Table, std::monostate{}, "mlt: the Markov chains' settings");
    mlt.flag = "";
    mlt.fields = {
        setting("mutations_per_pixel", T::Integer, std::monostate{}, "mutations a pixel (default: spp)")
            .at_least(1)
            .at_most(kMaxSpp)
            .with_flag(""),
        setting("large_step", T::Number, mlt_defaults.large_step,
                "the probability that a mutation is a large step (an independent sample)")
            .at_least(0)
            .at_most(1)
            .called("a probability")
            .with_flag(""),
        setting("bootstrap", T::Integer, mlt_defaults.bootstrap,
                "samples that estimate the image's brightness and start the chains")
            .at_least(1)
            .at_most(1e8)
            .with_flag(""),
        setting("chains", T::Integer, std::monostate{},
                "Markov chains run side by side (default: 1024, at most one a mutation)")
            .at_least(1)
            .at_most(1e6)
            .with_flag(""),
        setting("direct", T::Integer, std::monostate{},
                "camera samples a pixel of the emitters and background seen directly, rendered apart from "
                "the chains (default: the mutations a pixel; 0: the chains render them too)")
            .at_least(0)
            .at_most(kMaxSpp)
            .with_flag(""),
    };
    // BDPT's debugging aid (integrators/bdpt.h, BdptSettings::strategy_s): one strategy
    // alone. A table set in the scene only.
    RenderSetting bdpt = setting("bdpt", T::Table, std::monostate{}, "bdpt: render one connection strategy alone");
    bdpt.flag = "";
    bdpt.fields = {
        setting("s", T::Integer, std::monostate{}, "light subpath vertices of the strategy (with t; default: all)")
            .at_least(0)
            .at_most(kMaxDepth + 1)
            .with_flag(""),
        setting("t", T::Integer, std::monostate{}, "camera subpath vertices of the strategy (with s)")
            .at_least(1)
            .at_most(kMaxDepth + 1)
            .with_flag(""),
        setting("weighted", T::Boolean, false,
                "the strategy with its MIS weight (the strategies of one path length then add up to BDPT's)")
            .with_flag(""),
    };
    // Non-photorealistic rendering (gr-api.md): cel shading in the core, the lines, hatching
    // and painterly strokes image-space passes over the final image (raytracer/npr/).
    // No flags: a table (its fields' names would clash with the others').
    auto unflagged = [](RenderSetting s) {
        s.flag = "";
        return s;
    };
    RenderSetting outline = unflagged(setting("outline", T::Table, std::monostate{},
                                              "silhouette, boundary and crease lines found from the ray-traced image"));
    outline.fields = {
        unflagged(setting("width", T::Number, 1.5, "line width in pixels (0: no lines)")
                      .at_least(0)
                      .at_most(64)
                      .called("a width in pixels")),
        unflagged(setting("colour", T::Colour, Vec3(0, 0, 0), "the lines' (and hatching's ink) colour, linear RGB")),
        unflagged(setting("crease", T::Number, 40.0, "a crease line where the normal turns by more than this")
                      .at_least(0)
                      .at_most(180)
                      .called("degrees")),
    };
    RenderSetting painterly = unflagged(setting("painterly", T::Table, std::monostate{},
                                                "paint the final image in curved brush strokes (Hertzmann 1998)"));
    painterly.fields = {
        unflagged(setting("brush", T::Number, 8.0, "the largest brush's radius in pixels; each layer halves it")
                      .at_least(0.5)
                      .at_most(256)
                      .called("a radius in pixels")),
        unflagged(setting("layers", T::Integer, int64_t{3}, "layers of strokes, the largest brush first")
                      .at_least(1)
                      .at_most(8)),
        unflagged(setting("seed", T::Integer, int64_t{0}, "the strokes' order: the same seed, the same painting")
                      .at_least(0)
                      .at_most(4294967295.0)),
    };
    RenderSetting npr = unflagged(setting("npr", T::Table, std::monostate{},
                                          "non-photorealistic rendering: cel shading, outlines, hatching, painterly"));
    npr.fields = {
        unflagged(choice("shading", "NprShading", (int64_t)NprShading::Toon,
                         "'toon': cel shading (whitted; quantised diffuse and specular), 'phong': the integrator's")),
        unflagged(
            setting("bands", T::Integer, int64_t{3}, "toon: levels of the diffuse term").at_least(2).at_most(256)),
        outline,
        unflagged(setting("hatching", T::Boolean, false, "pen-and-ink hatching, denser where the image is darker")),
        painterly,
    };
    return {
        // The integers' maxima keep every value within what the core holds (32-bit counts,
        // a batch's sample indices) and what a render can finish.
        setting("spp", T::Integer, int64_t{1}, "samples per pixel (the most, with a noise threshold)")
            .at_least(1)
            .at_most(kMaxSpp),
        setting("seed", T::Integer, int64_t{0}, "random seed").at_least(0).at_most(4294967295.0),
        setting("max_depth", T::Integer, int64_t{whitted.max_depth},
                "whitted: mirror bounces; path: longest path in segments")
            .at_least(0)
            .at_most(kMaxDepth)
            .under(IntegratorKind::Path, int64_t{path.max_depth})
            .under(IntegratorKind::Photon, int64_t{path.max_depth})
            .under(IntegratorKind::Bdpt, int64_t{BdptSettings().max_depth})
            .under(IntegratorKind::Mlt, int64_t{MltSettings().max_depth})
            .under(IntegratorKind::Radiosity, int64_t{RadiositySettings().max_depth}),
        // The classic "quiet vertical gradient" behind everything (linear RGB), top and bottom.
        setting("background", T::Background, std::array<Vec3, 2>{Vec3(0.24, 0.30, 0.42), Vec3(0.03, 0.03, 0.05)},
                "background colour, {top=, bottom=} gradient or environment image path"),
        choice("integrator", "IntegratorKind", (int64_t)IntegratorKind::Whitted, "the integrator"),
        choice("sampler", "SamplerKind", (int64_t)path.sampler, "the sampler of the pixels' samples"),
        filter,
        // The classic look under Whitted; a physical render's under path and photon.
        choice("tonemap", "ToneMap", (int64_t)ToneMap::Clamp, "the PNG's tone curve")
            .under(IntegratorKind::Path, (int64_t)ToneMap::Srgb)
            .under(IntegratorKind::Photon, (int64_t)ToneMap::Srgb)
            .under(IntegratorKind::Bdpt, (int64_t)ToneMap::Srgb)
            .under(IntegratorKind::Mlt, (int64_t)ToneMap::Srgb)
            .under(IntegratorKind::Radiosity, (int64_t)ToneMap::Srgb),
        setting("exposure", T::Number, 0.0, "exposure in stops").at_least(-64).at_most(64).called("stops"),
        lens,
        setting("shutter", T::Interval, std::array<double, 2>{0, 0}, "{open, close}"),
        setting("min_spp", T::Integer, int64_t{16}, "adaptive sampling: samples before a pixel may stop")
            .at_least(1)
            .at_most(kMaxSpp),
        setting("noise_threshold", T::Number, 0.0, "adaptive sampling: relative noise at which a pixel stops")
            .at_least(0),
        // At most: each stored photon is 72 bytes, and each is traced.
        setting("photons", T::Integer, (int64_t)photon.photons, "photon mapping: photons emitted for the caustic map")
            .at_least(1)
            .at_most(1e8),
        setting("photon_k", T::Integer, int64_t{path.photon_k}, "photon mapping: photons in each caustic estimate")
            .at_least(1)
            .at_most(10000),
        rad,
        // Read by Python (raytracer/denoise.py) and by the film, which then also keeps a box-filtered beauty.
        setting("denoise", T::Boolean, false,
                "denoise the image with Intel Open Image Denoise, guided by the primary hits' albedo and normal"),
        // The scene builds it into the core's media (Scene::set_media): a gr.medium, no text form.
        setting("medium", T::Medium, std::monostate{}, "a gr.medium filling the space outside every solid (fog)")
            .with_flag(""),
        npr,
        mlt,
        bdpt,
    };
}

}  // namespace

const std::vector<RenderSetting>& render_settings() {
    static const std::vector<RenderSetting> settings = make_settings();
    return settings;
}

namespace {

// The fields every sampling integrator's settings share (WhittedSettings, PathSettings,
// BdptSettings, MltSettings): depth, threads, texture filtering, sampler, seed and the
// scene's area lights, from the options.
template <class Settings>
void fill_sampling(Settings& st, const IntegratorOptions& o,
                   const std::shared_ptr<const std::vector<AreaLight>>& lights) {
    st.max_depth = o.max_depth.value_or(st.max_depth);
    st.threads = o.threads;
    st.texture_filtering = o.texture_filtering;
    st.sampler = o.sampler;
    st.seed = o.seed;
    st.area_lights = lights;
}

// ... and those the physically based ones add (PathSettings, BdptSettings, MltSettings):
// the background with its environment and its sampling, and the roulette's depth.
template <class Settings>
void fill_physical(Settings& st, const IntegratorOptions& o, const Camera& camera, const IntegratorInputs& in,
                   const std::shared_ptr<const std::vector<AreaLight>>& lights) {
    st.background.top = o.background_top;
    st.background.bottom = o.background_bottom;
    st.background.up = camera.up;
    st.background.environment = in.environment;
    st.background.sampler = in.environment_sampler;
    fill_sampling(st, o, lights);
    st.rr_depth = o.rr_depth;
}

}  // namespace

IntegratorSettings integrator_settings(IntegratorKind kind, const IntegratorOptions& o, const Scene& scene,
                                       const Camera& camera, const IntegratorInputs& in) {
    auto area = scene.area_lights();  // found by the scene, once
    auto lights = area->empty() ? nullptr : area;
    if (kind == IntegratorKind::Whitted) {
        WhittedSettings st;
        st.ambient = o.ambient;
        st.background_top = o.background_top;
        st.background_bottom = o.background_bottom;
        fill_sampling(st, o, lights);
        st.toon_bands = o.toon_bands;
        st.environment = in.environment;
        return st;
    }
    if (kind == IntegratorKind::Radiosity) {
        RadiositySettings st;
        st.background_top = o.background_top;
        st.background_bottom = o.background_bottom;
        st.environment = in.environment;
        st.max_depth = o.max_depth.value_or(st.max_depth);
        st.threads = o.threads;
        st.texture_filtering = o.texture_filtering;
        st.sampler = o.sampler;
        st.seed = o.seed;
        st.area_lights = lights;
        st.solution = in.radiosity;
        st.gathers = std::max(1, o.radiosity_gathers);
        return st;
    }
    if (kind == IntegratorKind::Bdpt || kind == IntegratorKind::Mlt) {
        MltSettings st;
        fill_physical(st, o, camera, in, lights);
        if (kind == IntegratorKind::Bdpt) {
            st.strategy_s = o.bdpt_s, st.strategy_t = o.bdpt_t;
            st.strategy_weighted = o.bdpt_weighted;
            return BdptSettings(st);
        }
        st.mutations_per_pixel = o.mlt_mutations_per_pixel;
        st.large_step = o.mlt_large_step;
        st.bootstrap = o.mlt_bootstrap;
        st.chains = o.mlt_chains;
        st.skip_direct = o.mlt_direct > 0;
        st.shutter_open = o.mlt_shutter[0], st.shutter_close = o.mlt_shutter[1];
        return st;
    }
    PathSettings st;  // path, and photon: path with the caustic map
    fill_physical(st, o, camera, in, lights);
    if (in.caustics) {
        st.caustics = in.caustics;
        st.photon_k = o.photon_k;
    }
    return st;
}

}  // namespace rt
