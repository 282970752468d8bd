// Render settings, defined once: (a) IntegratorOptions, the typed settings a render's
// integrator is built from (_core.IntegratorOptions), and (b) the schema of the settings a
// user gives (gr.render's options table, the rt flags, a batch manifest's fields), exported
// as _core.render_settings: each setting's name, value type, default (under each
// integrator), bounds, choices (a _core enum's member names) and one-line doc. Python's
// driver, the Lua layer's checks, the CLI's parsers and the docs' tests read them from there
// (docs/architecture.md, "Adding a render setting").
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "cameras/camera.h"
#include "integrators/batch.h"
#include "integrators/kinds.h"
#include "integrators/mlt.h"
#include "integrators/photon.h"
#include "lights/environment.h"
#include "lights/environment_sampling.h"
#include "sampling/sampler.h"
#include "scene.h"

namespace rt {

// The PNG's tone curves (raytracer/imageio/write.py applies them; the render is linear).
enum class ToneMap : int { Clamp = 0, Srgb = 1, Filmic = 2 };

// The render option npr's shading (gr-api.md, "Non-photorealistic rendering"): the
// integrator's own, or cel shading (shading/phong.h toon; the Whitted integrator's).
enum class NprShading : int { Phong = 0, Toon = 1 };

constexpr int kIntegratorKinds = 6;  // IntegratorKind's members: a default for each
static_assert((int)IntegratorKind::Radiosity == kIntegratorKinds - 1, "a new integrator: count it here");

// What a render's integrator is built from besides the scene and camera. A field's default
// is the integrator's own (whitted.h, path.h), so each is stated once.
struct IntegratorOptions {
    Vec3 ambient{0, 0, 0};                                     // Whitted's ambient light
    Vec3 background_top{0, 0, 0}, background_bottom{0, 0, 0};  // the gradient (without an environment)
    std::optional<int> max_depth;  // unset: the integrator's default (WhittedSettings, PathSettings)
    int rr_depth = PathSettings().rr_depth;
    int threads = 0;  // 0: every core
    bool texture_filtering = PathSettings().texture_filtering;
    SamplerKind sampler = PathSettings().sampler;
    uint32_t seed = 0;
    int photon_k = PathSettings().photon_k;  // photon: nearest photons in a caustic estimate
    int toon_bands = 0;                      // whitted: > 0 cel shading with this many levels (npr)
    // mlt: the chains' settings (mutations_per_pixel: the render's, the table's or spp)
    int64_t mlt_mutations_per_pixel = MltSettings().mutations_per_pixel;
    double mlt_large_step = MltSettings().large_step;
    int64_t mlt_bootstrap = MltSettings().bootstrap;
    int64_t mlt_chains = MltSettings().chains;  // 0: MltSettings::kDefaultChains
    int64_t mlt_direct = 0;                     // the separate pass's samples a pixel (0: none)
    std::array<double, 2> mlt_shutter{0, 0};    // the core's shutter (the camera's time dimension)
    // bdpt: only strategy (s, t) (BdptSettings::strategy_s; -1: every strategy), weighted or not
    int bdpt_s = -1, bdpt_t = -1;
    bool bdpt_weighted = false;
    int radiosity_gathers = RadiositySettings().gathers;  // radiosity: gathers a camera sample (radiosity.h)
};

// What an integrator reads that is built once a render and outlives the options: the
// environment image (a view of it), its importance sampling, the caustic photon map.
struct IntegratorInputs {
    Environment environment;                                  // replaces the gradient when present
    const EnvironmentSampler* environment_sampler = nullptr;  // path, photon
    std::shared_ptr<const CausticMap> caustics;               // photon (path with a caustic map)
    std::shared_ptr<const RadiositySolution> radiosity;       // radiosity: the solved scene
};

// The settings of integrator `kind` (photon: path with inputs.caustics) for `scene` seen by
// `camera`; the area lights are the scene's own (found once, Scene::area_lights).
IntegratorSettings integrator_settings(IntegratorKind kind, const IntegratorOptions& options, const Scene& scene,
                                       const Camera& camera, const IntegratorInputs& inputs);

// The schema. A setting's value type says how its text (a flag's, a manifest field's) and
// its Lua value are read and checked:
//   Integer     a whole number within [minimum, maximum]
//   Number      a finite number within the bounds (minimum_exclusive: above the minimum)
//   Choice      one of the member names of the _core enum `choices`
//   Background  a colour, a {top=, bottom=} gradient or an environment image path
//   Filter      'NAME[:RADIUS]': a member name of `choices` (FilterKind), a radius
//   Table       a table of named `fields`, each a setting (the lens)
//   Interval    {open, close} with close >= open
//   Boolean     true or false
//   Medium      a gr.medium object (no text form: no flag)
//   Colour      an RGB colour {r, g, b} (or one number, a grey)
enum class SettingType : int { Integer, Number, Choice, Background, Filter, Table, Interval, Boolean, Medium, Colour };

// A default: none (the scene's own, e.g. the view vector's length), a whole number (or a
// Choice's or Filter's enum value), a number, a gradient (top, bottom), an interval, a
// boolean or a colour.
using SettingValue =
    std::variant<std::monostate, int64_t, double, std::array<Vec3, 2>, std::array<double, 2>, bool, Vec3>;

struct RenderSetting {
    std::string name;
    SettingType type;
    std::string doc;                                // one line: what it sets
    std::array<SettingValue, kIntegratorKinds> by;  // the default under each IntegratorKind
    std::optional<double> minimum, maximum;
    bool minimum_exclusive = false;
    std::string choices;                // Choice, Filter: the _core enum (its members' names are the choices)
    std::string noun = "a number";      // what an out-of-bounds value should be, in messages
    std::string flag;                   // the rt flag (--flag) and manifest field that set it; "" none
    std::vector<RenderSetting> fields;  // Table: its fields

    // Builders for the schema's list (settings.cpp).
    RenderSetting& at_least(double low, bool exclusive = false);
    RenderSetting& at_most(double high);
    RenderSetting& under(IntegratorKind kind, SettingValue value);
    RenderSetting& called(const std::string& noun);
    RenderSetting& with_flag(const std::string& flag);
};

// The user-facing render settings in the order the docs and `rt --help` list them.
const std::vector<RenderSetting>& render_settings();

}  // namespace rt
