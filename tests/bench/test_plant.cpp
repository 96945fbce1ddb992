// test_plant.cpp - the bench's plants (tools/bench/plant.hpp) without JSBSim: the wind option,
// the kinematic plant against the aircraft model it wraps, the JSBSim plant's pipe protocol
// and its refusals against stand-in plant programs (sh scripts), the plant program's lookup.
#include <sys/stat.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include <cmocka.h>
}

#include "flock/model.h"
#include "plant.hpp"
#include "scenario.hpp"

using namespace flockbench;

namespace {

std::string g_dir;

std::string script(const char* name, const std::string& body)
{
    const std::string path = g_dir + "/" + name;
    FILE* f = std::fopen(path.c_str(), "w");
    assert_non_null(f);
    std::fputs(("#!/bin/sh\n" + body).c_str(), f);
    std::fclose(f);
    chmod(path.c_str(), 0755);
    return path;
}

/// The message of what f throws (std::runtime_error), or "" if it does not throw.
template <class F> std::string thrown(F f)
{
    try {
        f();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

bool has(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

void test_parse_wind(void**)
{
    const Wind w = parse_wind("5@270");
    assert_true(w.speed_mps == 5.0 && w.from_deg == 270.0);
    const Wind w2 = parse_wind("0.5@-45.5");
    assert_true(w2.speed_mps == 0.5 && w2.from_deg == -45.5);
    for (const char* bad : {"5", "@270", "5@", "5@270x", "x@1", "5@@270", ""}) {
        assert_true(has(thrown([&] { parse_wind(bad); }), "SPEED@FROM_DEG"));
    }
    assert_true(has(thrown([] { parse_wind("15.5@0"); }), "0..15 m/s"));
    assert_true(has(thrown([] { parse_wind("-1@0"); }), "0..15 m/s"));
    assert_true(has(thrown([] { parse_wind("nan@0"); }), "0..15 m/s"));
    assert_true(has(thrown([] { parse_wind("5@400"); }), "-360..360"));
}

void test_kinematic_plant(void**)
{
    const std::vector<double> cmds = {-30 * FLOCK_PI / 180, -20 * FLOCK_PI / 180, -10 * FLOCK_PI / 180, 0.0,
                                      10 * FLOCK_PI / 180, 20 * FLOCK_PI / 180, 30 * FLOCK_PI / 180};
    std::string desc;
    const flockgen::RollData roll = load_roll("", cmds, 2.0, &desc);
    const AircraftModel model(roll, cmds, 18.0, 0.8, 9.81);
    std::vector<flockgen::Rng> rng = {flockgen::Rng(1), flockgen::Rng(2), flockgen::Rng(3)};
    std::vector<flockgen::Rng> ref_rng = rng;
    std::vector<AircraftState> a(3), ref(3);
    for (int i = 0; i < 3; ++i) a[i].x_m = ref[i].x_m = 100.0 * i;
    KinematicPlant plant(model, rng);
    const std::vector<double> sp = {cmds[4], cmds[2], cmds[3]};
    for (int k = 0; k < 5; ++k) {
        plant.step(a, sp, {1, 1, 0});  // aircraft 2 is external: not flown
        model.step(ref[0], sp[0], ref_rng[0]);
        model.step(ref[1], sp[1], ref_rng[1]);
    }
    for (int i = 0; i < 2; ++i) {
        assert_true(a[i].x_m == ref[i].x_m && a[i].y_m == ref[i].y_m && a[i].heading_rad == ref[i].heading_rad);
        assert_true(a[i].roll_rad == ref[i].roll_rad && a[i].roll_cmd_rad == sp[i]);
    }
    assert_true(a[2].x_m == 200.0 && a[2].y_m == 0.0 && a[2].roll_cmd_rad == 0.0);
}

const char* kState0 = "{\"id\": 0, \"x_m\": 1.5, \"y_m\": -2.25, \"altitude_m\": 170.0, \"heading_rad\": 0.5, "
                      "\"course_rad\": 0.4, \"roll_rad\": 0.0, \"airspeed_mps\": 18.0, \"groundspeed_mps\": 20.5}";

void test_jsbsim_pipe(void**)
{
    // A stand-in plant: records the requests, answers init and step with fixed states.
    const std::string log = g_dir + "/requests.txt";
    const std::string fake = script("fake-plant", "while read -r line; do echo \"$line\" >>" + log + "\n"
        "case \"$line\" in\n"
        "*'\"init\"'*) echo '{\"ok\": true, \"t_s\": 0.0, \"aircraft\": [" + std::string(kState0) + ", "
        "{\"id\": 2, \"x_m\": 300, \"y_m\": 4e1, \"altitude_m\": 230, \"heading_rad\": -3.0, \"roll_rad\": 0, \"airspeed_mps\": 18}]}' ;;\n"
        "*'\"step\"'*) echo '{\"ok\": true, \"t_s\": 2.0, \"aircraft\": [{\"id\": 0, \"x_m\": 37.5, \"y_m\": -2.0, "
        "\"altitude_m\": 170.1, \"heading_rad\": 0.52, \"roll_rad\": 0.17, \"airspeed_mps\": 17.9, \"name\": \"a\\\\\"b\", "
        "\"list\": [1, true, null, {}]}, {\"id\": 2, \"x_m\": 301, \"y_m\": 41, \"altitude_m\": 229.5, "
        "\"heading_rad\": -2.9, \"roll_rad\": -0.1, \"airspeed_mps\": 18.2}]}' ;;\n"
        "*'\"quit\"'*) echo '{\"ok\": true}'; exit 0 ;;\n"
        "esac; done\n");
    std::vector<AircraftState> a(3);
    a[0].altitude_m = 170.0;
    a[1].x_m = 99.0;  // external: neither sent nor overwritten
    a[2].x_m = 300.0;
    a[2].altitude_m = 230.0;
    const std::vector<char> sim = {1, 0, 1};
    {
        JsbsimPlant p({fake}, 7, 2.0, Wind{5.0, 270.0}, "moderate", "independent", a, sim);
        assert_true(a[0].x_m == 1.5 && a[0].y_m == -2.25 && a[0].heading_rad == 0.5 && a[2].y_m == 40.0);
        p.step(a, {0.125, 0.5, -0.375}, sim);  // exact in binary: written as they are
        assert_true(a[0].x_m == 37.5 && a[0].roll_rad == 0.17 && a[0].airspeed_mps == 17.9 && a[0].altitude_m == 170.1);
        assert_true(a[0].heading_rad == 0.52);  // the heading, not course_rad
        assert_true(a[2].x_m == 301.0 && a[2].heading_rad == -2.9 && a[2].roll_cmd_rad == -0.375);
        assert_true(a[1].x_m == 99.0 && a[1].roll_cmd_rad == 0.0);
    }
    // What it was sent: init with the two simulated aircraft, seed, wind, turbulence; the two setpoints; quit.
    FILE* f = std::fopen(log.c_str(), "r");
    assert_non_null(f);
    char buf[4096];
    std::vector<std::string> lines;
    while (std::fgets(buf, sizeof buf, f)) lines.push_back(buf);
    std::fclose(f);
    assert_int_equal(lines.size(), 3);
    assert_true(has(lines[0], "\"op\": \"init\"") && has(lines[0], "\"seed\": 7") && has(lines[0], "\"speed_mps\": 5") &&
                has(lines[0], "\"from_deg\": 270") && has(lines[0], "\"turbulence\": \"moderate\"") &&
                has(lines[0], "\"turbulence_field\": \"independent\"") &&
                has(lines[0], "\"id\": 0") && has(lines[0], "\"id\": 2") && !has(lines[0], "\"id\": 1"));
    assert_true(has(lines[1], "\"roll_setpoints_rad\": [0.125, -0.375]"));
    assert_true(has(lines[2], "\"op\": \"quit\""));
}

void test_jsbsim_refusals(void**)
{
    std::vector<AircraftState> a(2);
    const std::vector<char> sim = {1, 1};
    auto init = [&](const std::string& prog) { JsbsimPlant p({prog}, 1, 2.0, Wind{}, "none", "field", a, sim); };
    const std::string err = script("err-plant", "read -r line; echo '{\"ok\": false, \"error\": \"wind speed must be in [0, 15] m/s\"}'; exit 2\n");
    assert_string_equal(thrown([&] { init(err); }).c_str(), "JSBSim plant: wind speed must be in [0, 15] m/s");
    const std::string dead = script("dead-plant", "exit 2\n");
    assert_true(has(thrown([&] { init(dead); }), "ended without answering"));
    const std::string junk = script("junk-plant", "read -r line; echo 'this is not json'\n");
    assert_true(has(thrown([&] { init(junk); }), "not JSON"));
    const std::string few = script("few-plant", "read -r line; echo '{\"ok\": true, \"aircraft\": [" + std::string(kState0) + "]}'\n");
    assert_true(has(thrown([&] { init(few); }), "too few aircraft"));
    const std::string nonum = script("nonum-plant", "read -r line; echo '{\"ok\": true, \"aircraft\": [{\"x_m\": \"1\"}, {}]}'\n");
    assert_true(has(thrown([&] { init(nonum); }), "no number 'x_m'"));
    const std::string deep = script("deep-plant", "read -r line; echo '[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]'\n");
    assert_true(has(thrown([&] { init(deep); }), "not JSON"));
}

void test_plant_lookup(void**)
{
    RunConfig cfg;
    cfg.plant = "jsbsim";
    cfg.jsbsim_plant = g_dir + "/no-such-plant";
    assert_true(has(thrown([&] { jsbsim_plant_argv(cfg); }), "is not an executable program"));
    cfg.jsbsim_plant = script("given-plant", "exit 0\n");
    assert_true(jsbsim_plant_argv(cfg) == std::vector<std::string>{cfg.jsbsim_plant});
    cfg.jsbsim_plant.clear();
    setenv("FLOCK_PYTHON", (g_dir + "/no-venv/bin/python").c_str(), 1);
    assert_true(has(thrown([&] { jsbsim_plant_argv(cfg); }), "no Python environment for the JSBSim plant"));
    setenv("FLOCK_PYTHON", "/bin/sh", 1);  // any executable: the plant is the build tree's wrapper
    const std::vector<std::string> argv = jsbsim_plant_argv(cfg);
    assert_int_equal(argv.size(), 1);
    assert_true(has(argv[0], "python/flock-jsbsim"));
    unsetenv("FLOCK_PYTHON");
}

}  // namespace

int main()
{
    char tmpl[] = "/tmp/flock-test-plant-XXXXXX";
    if (!mkdtemp(tmpl)) return 1;
    g_dir = tmpl;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_wind),      cmocka_unit_test(test_kinematic_plant),
        cmocka_unit_test(test_jsbsim_pipe),     cmocka_unit_test(test_jsbsim_refusals),
        cmocka_unit_test(test_plant_lookup),
    };
    const int rc = cmocka_run_group_tests(tests, nullptr, nullptr);
    std::system(("rm -rf '" + g_dir + "'").c_str());
    return rc;
}
