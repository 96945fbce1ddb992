// config.cpp - presets, validation, TOML in and out; see config.hpp.
#include "flockgen/config.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "flock/model.h"
#include "flockgen/error.hpp"

namespace flockgen {

namespace {

std::string num(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    std::string s(buf);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a TOML float
    return s;
}

std::string quoted(const std::string& s)
{
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
            out += buf;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

// Reads typed values out of one TOML table, complaining about unknown keys.
class TableReader {
public:
    TableReader(const toml::table& t, std::string path, std::string origin)
        : t_(t), path_(std::move(path)), origin_(std::move(origin))
    {
    }
    std::string where(const std::string& key) const { return origin_ + ": " + (path_.empty() ? key : path_ + "." + key); }

    void number(const char* key, double& out)
    {
        const toml::node* n = take(key);
        if (!n) return;
        if (auto v = n->value<double>()) {
            out = *v;
        } else {
            throw Error(where(key) + " must be a number");
        }
    }
    void integer(const char* key, int64_t& out)
    {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_integer()) throw Error(where(key) + " must be an integer");
        out = *n->value<int64_t>();
    }
    void uinteger(const char* key, uint64_t& out)
    {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_integer()) throw Error(where(key) + " must be an integer");
        const int64_t v = *n->value<int64_t>();
        if (v < 0) throw Error(where(key) + " must be >= 0 (got " + std::to_string(v) + ")");
        out = static_cast<uint64_t>(v);
    }
    void u32(const char* key, uint32_t& out)
    {
        uint64_t v = out;
        uinteger(key, v);
        if (v > UINT32_MAX) throw Error(where(key) + " is too large");
        out = static_cast<uint32_t>(v);
    }
    void boolean(const char* key, bool& out)
    {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_boolean()) throw Error(where(key) + " must be true or false");
        out = *n->value<bool>();
    }
    void string(const char* key, std::string& out)
    {
        const toml::node* n = take(key);
        if (!n) return;
        if (!n->is_string()) throw Error(where(key) + " must be a string");
        out = *n->value<std::string>();
    }
    void numbers(const char* key, std::vector<double>& out)
    {
        const toml::node* n = take(key);
        if (!n) return;
        const toml::array* a = n->as_array();
        if (!a) throw Error(where(key) + " must be an array of numbers");
        std::vector<double> v;
        for (const toml::node& e : *a) {
            auto d = e.value<double>();
            if (!d) throw Error(where(key) + " must be an array of numbers");
            v.push_back(*d);
        }
        out = v;
    }
    // An array of rows, each an array of numbers; returns false if the key is absent.
    bool rows(const char* key, std::vector<std::vector<double>>& out)
    {
        const toml::node* n = take(key);
        if (!n) return false;
        const toml::array* a = n->as_array();
        if (!a) throw Error(where(key) + " must be an array of rows (arrays of numbers)");
        std::vector<std::vector<double>> v;
        for (const toml::node& row : *a) {
            const toml::array* r = row.as_array();
            if (!r) throw Error(where(key) + " must be an array of rows (arrays of numbers)");
            v.emplace_back();
            for (const toml::node& e : *r) {
                auto d = e.value<double>();
                if (!d) throw Error(where(key) + " must be an array of rows (arrays of numbers)");
                v.back().push_back(*d);
            }
        }
        out = v;
        return true;
    }
    bool has(const char* key) const { return t_.get(key) != nullptr; }
    const toml::table* table(const char* key)
    {
        const toml::node* n = take(key);
        if (!n) return nullptr;
        const toml::table* t = n->as_table();
        if (!t) throw Error(where(key) + " must be a table");
        return t;
    }
    std::string sub(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
    const std::string& origin() const { return origin_; }
    void finish() const
    {
        for (auto&& [k, v] : t_) {
            (void)v;
            const std::string key(k.str());
            bool known = false;
            for (const auto& u : used_) known = known || u == key;
            if (!known) throw Error(where(key) + ": unknown key");
        }
    }

private:
    const toml::node* take(const char* key)
    {
        used_.emplace_back(key);
        return t_.get(key);
    }
    const toml::table& t_;
    std::string path_, origin_;
    std::vector<std::string> used_;
};

void read_position_axis(TableReader& parent, const char* key, PositionAxis& a)
{
    if (const toml::table* t = parent.table(key)) {
        TableReader r(*t, parent.sub(key), parent.origin());
        r.number("first_m", a.first_m);
        r.number("step_m", a.step_m);
        r.integer("count", a.count);
        r.finish();
    }
}

void read_angle_axis(TableReader& parent, const char* key, AngleAxis& a)
{
    if (const toml::table* t = parent.table(key)) {
        TableReader r(*t, parent.sub(key), parent.origin());
        r.number("first_deg", a.first_deg);
        r.number("step_deg", a.step_deg);
        r.integer("count", a.count);
        r.finish();
    }
}

void apply_table(Config& c, const toml::table& root, const std::string& origin)
{
    TableReader top(root, "", origin);
    top.string("preset", c.preset_name);
    if (const toml::table* t = top.table("grid")) {
        TableReader r(*t, "grid", origin);
        read_position_axis(r, "z1", c.z1);
        read_position_axis(r, "z2", c.z2);
        read_angle_axis(r, "z3", c.z3);
        read_angle_axis(r, "commands", c.commands);
        r.finish();
    }
    if (const toml::table* t = top.table("cost")) {
        TableReader r(*t, "cost", origin);
        r.number("a_m", c.a_m);
        r.number("b_m", c.b_m);
        r.number("beta_per_m", c.beta_per_m);
        r.number("slot_bearing_deg", c.slot_bearing_deg);
        r.number("slot_width_deg", c.slot_width_deg);
        r.finish();
    }
    if (const toml::table* t = top.table("dynamics")) {
        TableReader r(*t, "dynamics", origin);
        r.number("airspeed_mean_mps", c.airspeed_mean_mps);
        r.number("airspeed_sigma_mps", c.airspeed_sigma_mps);
        r.number("drift_sigma_m", c.drift_sigma_m);
        r.number("step_s", c.step_s);
        r.number("gravity_mps2", c.gravity_mps2);
        r.finish();
    }
    if (const toml::table* t = top.table("solver")) {
        TableReader r(*t, "solver", origin);
        r.integer("horizon_k", c.horizon_k);
        r.integer("samples_np", c.samples_np);
        r.uinteger("seed", c.seed);
        r.boolean("mirror", c.mirror);
        r.string("mode", c.solver_mode);
        r.number("tolerance_m", c.tolerance_m);
        r.integer("max_iterations", c.max_iterations);
        r.finish();
    }
    if (const toml::table* t = top.table("leader")) {
        TableReader r(*t, "leader", origin);
        // One leader model per layer: a layer (preset < file < --set) that names one key
        // replaces the model of the layers before it; naming both in one is an error.
        const bool weights = r.has("command_weights"), rows = r.has("command_transitions");
        if (weights && rows) throw Error(r.where("command_weights") + ": set command_weights or command_transitions, not both");
        r.numbers("command_weights", c.leader_weights);
        if (weights) c.leader_transitions.clear();
        if (r.rows("command_transitions", c.leader_transitions) && c.leader_transitions.empty())
            throw Error(r.where("command_transitions") + " is empty: give one row per command");
        if (rows) c.leader_weights = {1.0, 1.0, 1.0};  // unused with rows; the canonical text names only the rows
        r.finish();
    }
    if (const toml::table* t = top.table("roll")) {
        TableReader r(*t, "roll", origin);
        r.string("file", c.roll_file);
        r.uinteger("seed", c.roll_seed);
        if (const toml::table* m = r.table("synthetic")) {
            TableReader s(*m, "roll.synthetic", origin);
            SyntheticRollParams& p = c.roll_model;
            s.number("natural_frequency_rad_s", p.natural_frequency_rad_s);
            s.number("damping_ratio", p.damping_ratio);
            s.number("rate_limit_deg_s", p.rate_limit_deg_s);
            s.number("gust_sigma_deg_s2", p.gust_sigma_deg_s2);
            s.number("gust_tau_s", p.gust_tau_s);
            s.number("sample_dt_s", p.sample_dt_s);
            s.u32("substeps", p.substeps);
            s.u32("windows", p.windows);
            s.finish();
        }
        r.finish();
    }
    if (const toml::table* t = top.table("output")) {
        TableReader r(*t, "output", origin);
        r.boolean("keep_stages", c.keep_stages);
        r.integer("deflate_level", c.deflate_level);
        r.finish();
    }
    top.finish();
}

bool finite(double v) { return std::isfinite(v); }

void check_position(const char* name, const PositionAxis& a)
{
    const std::string n = std::string("grid.") + name;
    if (a.count < 1) throw Error(n + ".count must be >= 1 (got " + std::to_string(a.count) + ")");
    if (a.count > 65536) throw Error(n + ".count must be <= 65536 (got " + std::to_string(a.count) + ")");
    if (!finite(a.first_m) || std::fabs(a.first_m) > 1e6) throw Error(n + ".first_m must be finite and within 1e6 m");
    if (!finite(a.step_m) || a.step_m < 1e-3 || a.step_m > 1e6) throw Error(n + ".step_m must be in [0.001, 1e6] m");
}

}  // namespace

Config Config::preset(const std::string& name)
{
    Config c;
    c.preset_name = name;
    if (name == "paper") return c;
    if (name == "flock") {
        // The default (docs/generator.md, "Defaults"): Table I's grid, cost and dynamics, with
        // 16 s of look-ahead and the bench leader's per-command chain fitted by flock-fit-leader
        // on bench seeds 101..120 (benchmarks/flight/fit_leader.sh, its leader-fit.toml):
        // docs/RESULTS.md, "Horizon and leader model".
        c.horizon_k = 8;
        c.leader_transitions = {{0.0, 0.28063668675629727, 0.7193633132437027},
                                {0.0392774369461486, 0.31422631220177233, 0.6464962508520791},
                                {0.08403929751347591, 0.7364780038254216, 0.17948269866110242},
                                {0.6971654040404041, 0.298917297979798, 0.00391729797979798},
                                {0.5502777777777779, 0.40236111111111117, 0.04736111111111112},
                                {0.2011111111111111, 0.6094444444444445, 0.18944444444444444},
                                {0.2481151473612063, 0.7518848526387937, 0.0}};
        return c;
    }
    if (name == "quick") {
        c.z1 = {-300.0, 10.0, 61};
        c.z2 = {-300.0, 10.0, 61};
        c.z3 = {0.0, 30.0, 12};
        c.samples_np = 100;
        c.roll_model.windows = 1200;
        return c;
    }
    if (name == "tiny") {
        c.z1 = {-200.0, 20.0, 21};
        c.z2 = {-200.0, 20.0, 21};
        c.z3 = {0.0, 30.0, 12};
        c.samples_np = 40;
        c.horizon_k = 3;
        c.roll_model.windows = 600;
        return c;
    }
    if (name == "micro") {
        // tiny's cells and dynamics over +-100 m (the annulus, 40-65 m, inside): 3.6x fewer states,
        // for the tests whose point is not the grid's extent (docs/generator.md, "Presets").
        c = preset("tiny");
        c.preset_name = name;
        c.z1 = {-100.0, 20.0, 11};
        c.z2 = {-100.0, 20.0, 11};
        return c;
    }
    if (name == "fine") {
        // The paper's grid at half the spacing in (z1, z2, z3): 2.5 m, 7.5 deg, 956 M states.
        c.z1 = {-300.0, 2.5, 241};
        c.z2 = {-300.0, 2.5, 241};
        c.z3 = {0.0, 7.5, 48};
        return c;
    }
    throw Error("unknown preset '" + name + "' (known: flock, paper, quick, tiny, micro, fine)");
}

std::vector<std::string> Config::preset_names() { return {"flock", "paper", "quick", "tiny", "micro", "fine"}; }

void Config::validate() const
{
    check_position("z1", z1);
    check_position("z2", z2);
    if (z3.count < 1) throw Error("grid.z3.count must be >= 1 (got " + std::to_string(z3.count) + ")");
    if (z3.count > 65536) throw Error("grid.z3.count must be <= 65536");
    if (!finite(z3.step_deg) || z3.step_deg < 1e-3) throw Error("grid.z3.step_deg must be >= 0.001");
    if (!finite(z3.first_deg) || std::fabs(z3.first_deg) > 360.0) throw Error("grid.z3.first_deg must be within +-360");
    if (std::fabs(static_cast<double>(z3.count) * z3.step_deg - 360.0) > 1e-6)
        throw Error("grid.z3 must span exactly 360 deg (count * step_deg = " +
                    num(static_cast<double>(z3.count) * z3.step_deg) + ")");
    if (commands.count < 1)
        throw Error("grid.commands.count must be >= 1 (got " + std::to_string(commands.count) +
                    "): the action set would be empty");
    if (commands.count > 255) throw Error("grid.commands.count must be <= 255");
    if (!finite(commands.step_deg) || commands.step_deg < 1e-3) throw Error("grid.commands.step_deg must be >= 0.001");
    if (!finite(commands.first_deg)) throw Error("grid.commands.first_deg must be finite");
    const double last = commands.first_deg + static_cast<double>(commands.count - 1) * commands.step_deg;
    if (commands.first_deg <= -90.0 || last >= 90.0) throw Error("grid.commands must lie inside (-90, 90) deg");
    {
        const double u = -commands.first_deg / commands.step_deg;
        if (std::fabs(u - std::round(u)) > 1e-3 || u < -1e-3 || u > static_cast<double>(commands.count - 1) + 1e-3)
            throw Error("grid.commands does not contain 0 deg (wings level): first_deg = " + num(commands.first_deg) +
                        ", step_deg = " + num(commands.step_deg));
    }
    const double points = static_cast<double>(z1.count) * static_cast<double>(z2.count) *
                          static_cast<double>(z3.count) * std::pow(static_cast<double>(commands.count), 3.0);
    if (points > 4294967295.0) throw Error("grid has " + num(points) + " points; at most 2^32 - 1 are supported");
    if (!finite(a_m) || !finite(b_m) || a_m < 0 || b_m < a_m) throw Error("cost: need 0 <= a_m <= b_m (finite)");
    if (!finite(beta_per_m) || beta_per_m < 0) throw Error("cost.beta_per_m must be >= 0");
    if (!finite(slot_width_deg) || slot_width_deg < 0 || slot_width_deg > 360)
        throw Error("cost.slot_width_deg must be in [0, 360] (0: no slot)");
    if (!finite(slot_bearing_deg) || std::fabs(slot_bearing_deg) > 180)
        throw Error("cost.slot_bearing_deg must be in [-180, 180]");
    if (slot_width_deg == 0 && slot_bearing_deg != 0)
        throw Error("cost.slot_bearing_deg needs cost.slot_width_deg > 0 (a slot's width)");
    if (!finite(airspeed_mean_mps) || airspeed_mean_mps <= 0 || airspeed_mean_mps > 200)
        throw Error("dynamics.airspeed_mean_mps must be in (0, 200]");
    if (!finite(airspeed_sigma_mps) || airspeed_sigma_mps < 0) throw Error("dynamics.airspeed_sigma_mps must be >= 0");
    if (!finite(drift_sigma_m) || drift_sigma_m < 0 || drift_sigma_m > 100)
        throw Error("dynamics.drift_sigma_m must be in [0, 100]");
    if (!finite(step_s) || step_s <= 0 || step_s > 60) throw Error("dynamics.step_s must be in (0, 60]");
    if (!finite(gravity_mps2) || gravity_mps2 <= 0) throw Error("dynamics.gravity_mps2 must be > 0");
    if (horizon_k < 1 || horizon_k > 1000)
        throw Error("solver.horizon_k must be in [1, 1000] (got " + std::to_string(horizon_k) + ")");
    if (solver_mode != "finite" && solver_mode != "average")
        throw Error("solver.mode must be \"finite\" or \"average\" (got \"" + solver_mode + "\")");
    if (!finite(tolerance_m) || tolerance_m <= 0) throw Error("solver.tolerance_m must be > 0");
    if (max_iterations < 1 || max_iterations > 100000)
        throw Error("solver.max_iterations must be in [1, 100000] (got " + std::to_string(max_iterations) + ")");
    if (solver_mode == "average" && keep_stages)
        throw Error("output.keep_stages needs solver.mode = \"finite\" (the average mode keeps its last two iterates)");
    if (samples_np < 1 || samples_np > 1000000)
        throw Error("solver.samples_np must be in [1, 1000000] (got " + std::to_string(samples_np) + ")");
    if (leader_weights.size() != 3)
        throw Error("leader.command_weights needs 3 values (decrease, hold, increase)");
    double sum = 0;
    for (double w : leader_weights) {
        if (!finite(w) || w < 0) throw Error("leader.command_weights must be finite and >= 0");
        sum += w;
    }
    if (sum <= 0) throw Error("leader.command_weights are all 0: the leader's command set is empty");
    if (commands.count > 1 && leader_weights[1] == 0 &&
        (leader_weights[0] == 0 || leader_weights[2] == 0))
        throw Error("leader.command_weights leave no available command at an end of the command set");
    if (commands.count == 1 && leader_weights[1] == 0)
        throw Error("leader.command_weights: with one command only 'hold' is available and its weight is 0");
    validate_leader_rows();
    if (deflate_level < 0 || deflate_level > 9) throw Error("output.deflate_level must be in [0, 9]");
    if (mirror) {
        const double lastc = commands.first_deg + static_cast<double>(commands.count - 1) * commands.step_deg;
        if (std::fabs(commands.first_deg + lastc) > 1e-9)
            throw Error("solver.mirror needs a command set symmetric about 0 deg");
    }
    if (roll_file.empty()) roll_model.validate(step_s);
    const flock_grid_t g = grid();
    if (flock_grid_validate(&g) != FLOCK_OK) throw Error("grid rejected by the runtime (flock_grid_validate)");
}

// leader.command_transitions (docs/model.md "Leader command model"): one row of
// (decrease, hold, increase) weights per command, each leaving an available command.
void Config::validate_leader_rows() const
{
    if (leader_transitions.empty()) return;
    const int64_t n = commands.count;
    if (static_cast<int64_t>(leader_transitions.size()) != n)
        throw Error("leader.command_transitions needs one row per command: " + std::to_string(n) + " rows, got " +
                    std::to_string(leader_transitions.size()));
    for (int64_t c = 0; c < n; ++c) {
        const std::vector<double>& w = leader_transitions[static_cast<std::size_t>(c)];
        const std::string row = "leader.command_transitions row " + std::to_string(c) + " (command " +
                                num(commands.first_deg + static_cast<double>(c) * commands.step_deg) + " deg)";
        if (w.size() != 3) throw Error(row + " needs 3 values (decrease, hold, increase)");
        double avail = 0;
        for (int k = 0; k < 3; ++k) {
            if (!finite(w[static_cast<std::size_t>(k)]) || w[static_cast<std::size_t>(k)] < 0)
                throw Error(row + " must be finite and >= 0");
            const int64_t t = c + k - 1;
            if (t >= 0 && t < n) avail += w[static_cast<std::size_t>(k)];
        }
        if (avail <= 0) throw Error(row + " leaves no available command (its weights inside the set are all 0)");
    }
}

flock_grid_t Config::grid() const
{
    flock_grid_t g;
    g.axis[FLOCK_Z1] = {static_cast<float>(z1.first_m), static_cast<float>(z1.step_m),
                        static_cast<uint32_t>(z1.count), 0u};
    g.axis[FLOCK_Z2] = {static_cast<float>(z2.first_m), static_cast<float>(z2.step_m),
                        static_cast<uint32_t>(z2.count), 0u};
    g.axis[FLOCK_Z3] = {static_cast<float>(z3.first_deg) * FLOCK_DEG_TO_RAD_F,
                        static_cast<float>(z3.step_deg) * FLOCK_DEG_TO_RAD_F, static_cast<uint32_t>(z3.count), 1u};
    for (int i = FLOCK_Z4; i <= FLOCK_Z6; ++i)
        g.axis[i] = {static_cast<float>(commands.first_deg) * FLOCK_DEG_TO_RAD_F,
                     static_cast<float>(commands.step_deg) * FLOCK_DEG_TO_RAD_F,
                     static_cast<uint32_t>(commands.count), 0u};
    return g;
}

std::vector<double> Config::command_values_rad() const
{
    const flock_grid_t g = grid();
    const flock_axis_t& a = g.axis[FLOCK_Z4];
    std::vector<double> v(a.count);
    for (uint32_t i = 0; i < a.count; ++i) v[i] = static_cast<double>(a.first + static_cast<float>(i) * a.step);
    return v;
}

flock_cost_params_t Config::cost() const
{
    // Degrees to radians in double, then one rounding: +-180 and 360 give exactly FLOCK_PI_F, FLOCK_TWO_PI_F.
    const double rad = FLOCK_PI / 180.0;
    return {static_cast<float>(a_m), static_cast<float>(b_m), static_cast<float>(beta_per_m),
            static_cast<float>(slot_bearing_deg * rad), static_cast<float>(slot_width_deg * rad)};
}

std::string Config::canonical_toml() const
{
    std::ostringstream o;
    auto pos = [&](const char* n, const PositionAxis& a) {
        o << n << " = { first_m = " << num(a.first_m) << ", step_m = " << num(a.step_m) << ", count = " << a.count
          << " }\n";
    };
    auto ang = [&](const char* n, const AngleAxis& a) {
        o << n << " = { first_deg = " << num(a.first_deg) << ", step_deg = " << num(a.step_deg)
          << ", count = " << a.count << " }\n";
    };
    o << "# flockgen canonical configuration\n";
    o << "preset = " << quoted(preset_name) << "\n\n[grid]\n";
    pos("z1", z1);
    pos("z2", z2);
    ang("z3", z3);
    ang("commands", commands);
    o << "\n[cost]\na_m = " << num(a_m) << "\nb_m = " << num(b_m) << "\nbeta_per_m = " << num(beta_per_m) << "\n";
    // Only a slot is written: without one the text, its hash and every file stay as before slots.
    if (slot_width_deg != 0)
        o << "slot_bearing_deg = " << num(slot_bearing_deg) << "\nslot_width_deg = " << num(slot_width_deg) << "\n";
    o << "\n[dynamics]\nairspeed_mean_mps = " << num(airspeed_mean_mps)
      << "\nairspeed_sigma_mps = " << num(airspeed_sigma_mps) << "\nstep_s = " << num(step_s)
      << "\ngravity_mps2 = " << num(gravity_mps2) << "\n";
    // Only when set: a config without drift keeps its text, its hash and every file.
    if (drift_sigma_m != 0) o << "drift_sigma_m = " << num(drift_sigma_m) << "\n";
    o << "\n[solver]\nhorizon_k = " << horizon_k << "\nsamples_np = " << samples_np << "\nseed = " << seed
      << "\nmirror = " << (mirror ? "true" : "false") << "\n";
    if (solver_mode != "finite")  // absent in the finite mode: its configs hash as before
        o << "mode = " << quoted(solver_mode) << "\ntolerance_m = " << num(tolerance_m)
          << "\nmax_iterations = " << max_iterations << "\n";
    if (leader_transitions.empty()) {
        o << "\n[leader]\ncommand_weights = [" << num(leader_weights.at(0)) << ", " << num(leader_weights.at(1)) << ", "
          << num(leader_weights.at(2)) << "]\n";
    } else {
        // Only when set, so that a config without it keeps its text and hash.
        o << "\n[leader]\ncommand_transitions = [";
        for (std::size_t c = 0; c < leader_transitions.size(); ++c) {
            const std::vector<double>& w = leader_transitions[c];
            o << (c ? ", " : "") << "[" << num(w.at(0)) << ", " << num(w.at(1)) << ", " << num(w.at(2)) << "]";
        }
        o << "]\n";
    }
    o << "\n[roll]\nfile = " << quoted(roll_file) << "\nseed = " << roll_seed << "\n";
    o << "\n[roll.synthetic]\nnatural_frequency_rad_s = " << num(roll_model.natural_frequency_rad_s)
      << "\ndamping_ratio = " << num(roll_model.damping_ratio) << "\nrate_limit_deg_s = "
      << num(roll_model.rate_limit_deg_s) << "\ngust_sigma_deg_s2 = " << num(roll_model.gust_sigma_deg_s2)
      << "\ngust_tau_s = " << num(roll_model.gust_tau_s) << "\nsample_dt_s = " << num(roll_model.sample_dt_s)
      << "\nsubsteps = " << roll_model.substeps << "\nwindows = " << roll_model.windows << "\n";
    o << "\n[output]\nkeep_stages = " << (keep_stages ? "true" : "false") << "\ndeflate_level = " << deflate_level
      << "\n";
    return o.str();
}

uint64_t fnv1a64(const void* data, std::size_t size)
{
    const unsigned char* p = static_cast<const unsigned char*>(data);
    uint64_t h = 14695981039346656037ull;
    for (std::size_t i = 0; i < size; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

uint64_t Config::hash() const
{
    const std::string t = canonical_toml();
    return fnv1a64(t.data(), t.size());
}

void apply_toml_text(Config& config, const std::string& text, const std::string& origin)
{
    toml::table t;
    try {
        t = toml::parse(text, origin);
    } catch (const toml::parse_error& e) {
        const auto& src = e.source();
        throw Error(origin + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column) + ": " +
                    std::string(e.description()));
    }
    apply_table(config, t, origin);
}

void apply_toml_file(Config& config, const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("config '" + path + "': cannot open for reading");
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw Error("config '" + path + "': read error");
    apply_toml_text(config, s.str(), path);
}

void apply_override(Config& config, const std::string& assignment)
{
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set '" + assignment + "': expected section.key=value");
    std::string key = assignment.substr(0, eq);
    const std::string value = assignment.substr(eq + 1);
    // Build "[section]\nkey = value" from a dotted key.
    const auto dot = key.rfind('.');
    std::string text;
    if (dot == std::string::npos) {
        text = key + " = " + value + "\n";
    } else {
        text = "[" + key.substr(0, dot) + "]\n" + key.substr(dot + 1) + " = " + value + "\n";
    }
    apply_toml_text(config, text, "--set " + key);
}

}  // namespace flockgen
