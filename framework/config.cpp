#include "config.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace poltrack {
namespace {

// Labels and variant names become file names and CSV fields.
constexpr std::string_view kNameRule =
    "a name may only hold letters, digits and '_', '-', '.', '+', '=', '[', ']'";
bool valid_name(const std::string& n) {
  if (n.empty() || n.size() > 100) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || std::string_view("_-.+=[]").find(c) != std::string_view::npos))
      return false;
  return true;
}

struct TopOptions {
  std::string experiment;
  std::string description;
  std::int64_t seed = 1;
  std::int64_t trials = 100;
  std::int64_t periods = 1000;
  double period = 1e-6;
  std::string validate() const {
    if (experiment.empty()) return "experiment name must not be empty";
    for (char c : experiment)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
        return "experiment name may only hold letters, digits, '_', '-' and '.'";
    return {};
  }
};

const Schema<TopOptions>& top_schema() {
  static const Schema<TopOptions> s = [] {
    Schema<TopOptions> s;
    s.text("experiment", &TopOptions::experiment, "name; outputs go to results/<name>/")
        .text("description", &TopOptions::description, "free text, copied to the manifest")
        .integer("seed", &TopOptions::seed, "", "master seed of all random streams", between(0, 9.007199254740991e15))
        .integer("trials", &TopOptions::trials, "count", "Monte Carlo trials per strategy and variant", between(1, 1e9))
        .integer("periods", &TopOptions::periods, "periods", "loop periods per trial (errors of every period are kept)", between(1, 1e8))
        .number("period", &TopOptions::period, "s", "loop period T", Range{0.0, 1.0, true, false})
        .require("experiment");
    return s;
  }();
  return s;
}

const Schema<StageParams>& stage_schema() {
  static const Schema<StageParams> s = [] {
    Schema<StageParams> s;
    s.number("v_pi", &StageParams::v_pi, "V", "voltage for a 180 degree TE/TM phase shift (non-zero)")
        .number("v0", &StageParams::v0, "V", "voltage converting all power TE -> TM (non-zero)")
        .number("va_bias", &StageParams::va_bias, "V", "bias of electrode A")
        .number("vc_bias", &StageParams::vc_bias, "V", "bias of electrode C");
    return s;
  }();
  return s;
}

const Schema<PolarimeterOptions>& polarimeter_schema() {
  static const Schema<PolarimeterOptions> s = [] {
    Schema<PolarimeterOptions> s;
    s.number("noise", &PolarimeterOptions::noise, "rad", "angular noise per tangent axis", at_least(0))
        .number_alias("noise_deg", &PolarimeterOptions::noise, "deg", 3.14159265358979323846 / 180.0,
                      "the same in degrees", at_least(0));
    return s;
  }();
  return s;
}

const Schema<CalibrationOptions>& calibration_schema() {
  static const Schema<CalibrationOptions> s = [] {
    Schema<CalibrationOptions> s;
    s.number("error_mean", &CalibrationOptions::error_mean, "V", "mean error of each estimated device parameter")
        .number("error_sd", &CalibrationOptions::error_sd, "V", "standard deviation of that error", at_least(0));
    return s;
  }();
  return s;
}

struct Section {
  Entries entries;
  YAML::Mark mark = YAML::Mark::null_mark();
  bool present = false;
};

Section section_of(const YAML::Node& n, const Where& w) {
  Section s;
  if (!n.IsDefined()) return s;
  s.entries = entries_of(n, w);
  s.mark = n.Mark();
  s.present = true;
  return s;
}

Section overlay_section(const Section& base, const Section& patch) {
  if (!patch.present) return base;
  if (!base.present) return patch;
  return {overlay(base.entries, patch.entries), patch.mark, true};
}

// A plugin section: `key: name` picks the plugin; the other keys are its parameters.
// A variant naming another plugin starts from that plugin's defaults.
Section overlay_plugin(const Section& base, const Section& patch, std::string_view key) {
  if (patch.present && base.present) {
    const YAML::Node* a = find_entry(base.entries, key);
    const YAML::Node* b = find_entry(patch.entries, key);
    if (a && b && a->IsScalar() && b->IsScalar() && a->Scalar() != b->Scalar()) return patch;
  }
  return overlay_section(base, patch);
}

template <class Product>
Built<Product> build_plugin(const Section& s, std::string_view key, const PluginRegistry<Product>& reg,
                            const Where& w, std::string& name_out) {
  if (!s.present) w.fail(s.mark, fmt::format("missing required section (give '{}: NAME')", key));
  const YAML::Node* name = find_entry(s.entries, key);
  if (!name) w.child(key).fail(s.mark, fmt::format("missing required key; valid: {}", join_names(reg.names())));
  name_out = parse_text(*name, w.child(key));
  const Plugin<Product>& plugin = reg.find(name_out, w.child(key), *name);
  Entries params;
  for (const auto& e : s.entries)
    if (e.first.Scalar() != key) params.push_back(e);
  return plugin.build(params, w, s.mark);
}

DeviceOptions parse_device(const Section& s, const Where& w) {
  DeviceOptions d;
  if (!s.present) return d;
  check_keys(s.entries, {"stages", "v_limit", "initial"}, w, "device");
  if (const YAML::Node* st = find_entry(s.entries, "stages")) {
    const Where ws = w.child("stages");
    if (!st->IsSequence() || st->size() == 0 || st->size() > static_cast<std::size_t>(kMaxStages))
      ws.fail(*st, fmt::format("expected a list of 1 to {} stages", kMaxStages));
    d.stages.clear();
    for (std::size_t i = 0; i < st->size(); ++i) {
      const YAML::Node n = (*st)[i];
      StageParams p;
      stage_schema().apply(entries_of(n, ws.index(i)), ws.index(i), n.Mark(), p, "a stage");
      d.stages.push_back(p);
    }
  }
  if (const YAML::Node* v = find_entry(s.entries, "v_limit"))
    d.v_limit = parse_number(*v, w.child("v_limit"), positive());
  if (const YAML::Node* v = find_entry(s.entries, "initial")) {
    d.initial = parse_numbers(*v, w.child("initial"), any_finite());
    if (d.initial.size() != 2 * d.stages.size())
      w.child("initial").fail(*v, fmt::format("expected {} voltages (Va, Vc per stage), got {}",
                                              2 * d.stages.size(), d.initial.size()));
    for (double x : d.initial)
      if (std::abs(x) > d.v_limit)
        w.child("initial").fail(*v, fmt::format("voltage {} V is beyond v_limit {} V", x, d.v_limit));
  }
  return d;
}

struct RawScenario {
  std::optional<YAML::Node> start_sop;
  Section drift, targets, device, polarimeter, calibration;
  YAML::Mark mark = YAML::Mark::null_mark();
};

RawScenario raw_scenario(const YAML::Node& n, const Where& w) {
  RawScenario r;
  if (!n.IsDefined()) return r;
  r.mark = n.Mark();
  const Entries e = entries_of(n, w);
  check_keys(e, {"start_sop", "drift", "targets", "device", "polarimeter", "calibration"}, w, "scenario");
  if (const YAML::Node* x = find_entry(e, "start_sop")) r.start_sop = *x;
  auto sec = [&](std::string_view key) {
    const YAML::Node* x = find_entry(e, key);
    return x ? section_of(*x, w.child(key)) : Section{};
  };
  r.drift = sec("drift");
  r.targets = sec("targets");
  r.device = sec("device");
  r.polarimeter = sec("polarimeter");
  r.calibration = sec("calibration");
  return r;
}

RawScenario overlay_scenario(const RawScenario& base, const RawScenario& patch) {
  RawScenario r = base;
  if (patch.start_sop) r.start_sop = patch.start_sop;
  r.drift = overlay_plugin(base.drift, patch.drift, "plant");
  r.targets = overlay_plugin(base.targets, patch.targets, "plant");
  r.device = overlay_section(base.device, patch.device);
  r.polarimeter = overlay_section(base.polarimeter, patch.polarimeter);
  r.calibration = overlay_section(base.calibration, patch.calibration);
  return r;
}

// Builds a scenario. With `partial`, plugin sections that do not name their plant
// are skipped instead of required: that checks a base scenario that variants
// complete, at the base's own key paths.
ScenarioSpec build_scenario(const RawScenario& r, const YAML::Mark& where_mark, const Where& w,
                            const Registry& reg, bool partial = false) {
  ScenarioSpec s;
  if (r.start_sop) s.start_sop = parse_sop(*r.start_sop, w.child("start_sop"));
  Section drift = r.drift, targets = r.targets;
  if (!drift.present) drift.mark = where_mark;
  if (!targets.present) targets.mark = where_mark;
  auto named = [](const Section& x) { return x.present && find_entry(x.entries, "plant"); };
  if (!partial || named(drift)) s.drift = build_plugin(drift, "plant", reg.drifts, w.child("drift"), s.drift_name);
  if (!partial || named(targets))
    s.targets = build_plugin(targets, "plant", reg.targets, w.child("targets"), s.targets_name);
  s.device = parse_device(r.device, w.child("device"));
  if (r.polarimeter.present)
    polarimeter_schema().apply(r.polarimeter.entries, w.child("polarimeter"), r.polarimeter.mark,
                               s.polarimeter, "polarimeter");
  if (r.calibration.present)
    calibration_schema().apply(r.calibration.entries, w.child("calibration"), r.calibration.mark,
                               s.calibration, "calibration");
  return s;
}

std::vector<StrategySpec> build_strategies(const YAML::Node& n, const Where& w, const Registry& reg) {
  if (!n.IsSequence() || n.size() == 0)
    w.fail(n, fmt::format("expected a non-empty list of strategies; valid: {}", join_names(reg.strategies.names())));
  std::vector<StrategySpec> out;
  std::set<std::string> labels;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node item = n[i];
    const Where wi = w.index(i);
    Entries e = entries_of(item, wi);
    const YAML::Node* name = find_entry(e, "strategy");
    if (!name) wi.child("strategy").fail(item, fmt::format("missing required key; valid: {}", join_names(reg.strategies.names())));
    StrategySpec spec;
    spec.name = parse_text(*name, wi.child("strategy"));
    const Plugin<Strategy>& plugin = reg.strategies.find(spec.name, wi.child("strategy"), *name);
    Entries params;
    const YAML::Node* label = nullptr;
    for (const auto& kv : e) {
      if (kv.first.Scalar() == "strategy") continue;
      if (kv.first.Scalar() == "label") {
        label = &kv.second;
        continue;
      }
      params.push_back(kv);
    }
    spec.built = plugin.build(params, wi, item.Mark());
    if (label) {
      spec.label = parse_text(*label, wi.child("label"));
      if (!valid_name(spec.label))
        wi.child("label").fail(*label, fmt::format("'{}': {}", spec.label, kNameRule));
    } else {
      spec.label = spec.name + (spec.built.oracle ? "[oracle]" : "");
    }
    if (!labels.insert(spec.label).second)
      wi.child("label").fail(label ? *label : item, fmt::format("label '{}' is used twice; give each strategy a distinct 'label'", spec.label));
    out.push_back(std::move(spec));
  }
  return out;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

nlohmann::json sop_json(const Stokes& s) { return {s.x(), s.y(), s.z()}; }

}  // namespace

void normalize(ExperimentConfig& cfg) {
  nlohmann::json j;
  j["experiment"] = cfg.experiment;
  j["description"] = cfg.description;
  j["seed"] = cfg.seed;
  j["trials"] = cfg.trials;
  j["periods"] = cfg.clock.periods;
  j["period_s"] = cfg.clock.period_s;
  j["traces"] = cfg.traces;
  j["variants"] = nlohmann::json::array();
  for (const auto& v : cfg.variants) {
    nlohmann::json jv;
    jv["name"] = v.name;
    jv["description"] = v.description;
    const ScenarioSpec& s = v.scenario;
    auto& js = jv["scenario"];
    js["start_sop"] = sop_json(s.start_sop);
    js["drift"] = s.drift.params;
    js["drift"]["plant"] = s.drift_name;
    js["targets"] = s.targets.params;
    js["targets"]["plant"] = s.targets_name;
    js["device"]["v_limit_V"] = s.device.v_limit;
    js["device"]["initial_V"] = s.device.initial;
    for (const auto& st : s.device.stages)
      js["device"]["stages"].push_back(stage_schema().to_json(st));
    js["polarimeter"] = polarimeter_schema().to_json(s.polarimeter);
    js["calibration"] = calibration_schema().to_json(s.calibration);
    for (const auto& st : v.strategies) {
      nlohmann::json p = st.built.params;
      p["strategy"] = st.name;
      p["label"] = st.label;
      p["oracle"] = st.built.oracle;
      jv["strategies"].push_back(p);
    }
    j["variants"].push_back(jv);
  }
  cfg.normalized = j;
  cfg.hash = fmt::format("{:016x}", fnv1a(j.dump()));
}

ExperimentConfig parse_experiment(const std::string& text, const std::string& file,
                                  const Registry& reg, const Overrides& ov) {
  const Where root{file, ""};
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    root.fail(e.mark, "not valid YAML: " + e.msg);
  }
  if (!doc.IsDefined() || doc.IsNull()) root.fail(YAML::Mark::null_mark(), "the file is empty");
  const Entries e = entries_of(doc, root);

  TopOptions top;
  top_schema().apply(e, root, doc.Mark(), top, "the experiment",
                     {"traces", "scenario", "strategies", "variants"});
  ExperimentConfig cfg;
  cfg.file = file;
  cfg.experiment = top.experiment;
  cfg.description = top.description;
  cfg.seed = static_cast<std::uint64_t>(top.seed);
  cfg.trials = top.trials;
  cfg.clock.periods = top.periods;
  cfg.clock.period_s = top.period;
  if (ov.trials) {
    if (*ov.trials < 1 || *ov.trials > 1000000000)
      throw InputError(fmt::format("--trials: must be >= 1 and <= 1e9, got {}", *ov.trials));
    cfg.trials = *ov.trials;
  }
  if (ov.seed) cfg.seed = *ov.seed;

  if (const YAML::Node* t = find_entry(e, "traces")) {
    const Where wt = root.child("traces");
    if (!t->IsSequence()) wt.fail(*t, "expected a list of trial indices");
    std::set<std::int64_t> seen;
    for (std::size_t i = 0; i < t->size(); ++i) {
      const std::int64_t k = parse_integer((*t)[i], wt.index(i), at_least(0));
      if (seen.insert(k).second) cfg.traces.push_back(k);
    }
  }

  const YAML::Node* scen = find_entry(e, "scenario");
  const RawScenario base = scen ? raw_scenario(*scen, root.child("scenario")) : RawScenario{};
  const YAML::Node* strategies = find_entry(e, "strategies");
  const YAML::Node* variants = find_entry(e, "variants");

  if (!variants) {
    if (!strategies) root.child("strategies").fail(doc, "missing required key");
    VariantSpec v;
    v.name = "default";
    v.scenario = build_scenario(base, scen ? scen->Mark() : doc.Mark(), root.child("scenario"), reg);
    v.strategies = build_strategies(*strategies, root.child("strategies"), reg);
    cfg.variants.push_back(std::move(v));
  } else {
    // Errors in the base scenario are reported at its own key paths, not as a variant's.
    build_scenario(base, scen ? scen->Mark() : doc.Mark(), root.child("scenario"), reg, true);
    const Where wv = root.child("variants");
    if (!variants->IsSequence() || variants->size() == 0) wv.fail(*variants, "expected a non-empty list of variants");
    std::set<std::string> names;
    for (std::size_t i = 0; i < variants->size(); ++i) {
      const YAML::Node item = (*variants)[i];
      const Where wi = wv.index(i);
      const Entries ve = entries_of(item, wi);
      check_keys(ve, {"name", "description", "scenario", "strategies"}, wi, "a variant");
      VariantSpec v;
      const YAML::Node* name = find_entry(ve, "name");
      if (!name) wi.child("name").fail(item, "missing required key");
      v.name = parse_text(*name, wi.child("name"));
      if (!valid_name(v.name)) wi.child("name").fail(*name, fmt::format("'{}': {}", v.name, kNameRule));
      if (!names.insert(v.name).second) wi.child("name").fail(*name, fmt::format("variant '{}' is named twice", v.name));
      if (const YAML::Node* d = find_entry(ve, "description")) v.description = parse_text(*d, wi.child("description"));
      const YAML::Node* vs = find_entry(ve, "scenario");
      const RawScenario patch = vs ? raw_scenario(*vs, wi.child("scenario")) : RawScenario{};
      v.scenario = build_scenario(overlay_scenario(base, patch), item.Mark(), wi.child("scenario"), reg);
      if (const YAML::Node* vst = find_entry(ve, "strategies")) {
        v.strategies = build_strategies(*vst, wi.child("strategies"), reg);
      } else {
        if (!strategies) wi.child("strategies").fail(item, "missing: give 'strategies' here or at the top level");
        v.strategies = build_strategies(*strategies, root.child("strategies"), reg);
      }
      cfg.variants.push_back(std::move(v));
    }
  }
  normalize(cfg);
  return cfg;
}

ExperimentConfig load_experiment(const std::string& path, const Registry& reg, const Overrides& ov) {
  if (std::filesystem::is_directory(path))
    throw InputError(fmt::format("{}: is a directory, not a configuration file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the configuration file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: cannot read the configuration file", path));
  return parse_experiment(ss.str(), path, reg, ov);
}

}  // namespace poltrack
