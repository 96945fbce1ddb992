// faults.cpp - see faults.hpp.
#include "faults.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace flockbench {

namespace {

double number(const std::string& s, const std::string& spec, const char* what)
{
    if (s.empty()) throw std::invalid_argument("fault '" + spec + "': missing " + what);
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) {
        throw std::invalid_argument("fault '" + spec + "': " + what + " '" + s + "' is not a number");
    }
    return v;
}

}  // namespace

Fault parse_fault(const std::string& spec)
{
    Fault f;
    f.text = spec;
    const auto at = spec.find('@');
    if (at == std::string::npos) {
        throw std::invalid_argument("fault '" + spec + "': expected KIND[:VALUE]@T0-T1");
    }
    const std::string head = spec.substr(0, at);
    const std::string window = spec.substr(at + 1);
    const auto colon = head.find(':');
    const std::string kind = head.substr(0, colon);
    const std::string value = colon == std::string::npos ? "" : head.substr(colon + 1);
    const auto dash = window.find('-', 1);
    if (dash == std::string::npos) {
        throw std::invalid_argument("fault '" + spec + "': window must be T0-T1 in seconds");
    }
    f.t0_s = number(window.substr(0, dash), spec, "start time");
    f.t1_s = number(window.substr(dash + 1), spec, "end time");
    if (!(f.t0_s >= 0.0 && f.t1_s > f.t0_s)) {
        throw std::invalid_argument("fault '" + spec + "': need 0 <= T0 < T1");
    }
    auto need_value = [&](const char* what) { f.value = number(value, spec, what); };
    if (kind == "loss") {
        f.kind = Fault::Kind::loss;
        need_value("rate");
        if (!(f.value >= 0.0 && f.value <= 1.0)) throw std::invalid_argument("fault '" + spec + "': rate must be in 0..1");
    } else if (kind == "delay") {
        f.kind = Fault::Kind::delay;
        need_value("delay in seconds");
        if (!(f.value > 0.0 && f.value <= 60.0)) throw std::invalid_argument("fault '" + spec + "': delay must be in (0, 60] s");
    } else if (kind == "silent") {
        f.kind = Fault::Kind::silent;
        if (!value.empty()) throw std::invalid_argument("fault '" + spec + "': silent takes no value");
    } else if (kind == "kill") {
        f.kind = Fault::Kind::kill;
        need_value("aircraft id");
        if (!(f.value >= 0.0 && f.value == std::floor(f.value))) throw std::invalid_argument("fault '" + spec + "': id must be an integer");
    } else if (kind == "garbage") {
        f.kind = Fault::Kind::garbage;
        need_value("messages per step");
        if (!(f.value >= 1.0 && f.value <= 100.0 && f.value == std::floor(f.value))) throw std::invalid_argument("fault '" + spec + "': count must be an integer 1..100");
    } else if (kind == "implausible") {
        f.kind = Fault::Kind::implausible;
        if (!value.empty()) throw std::invalid_argument("fault '" + spec + "': implausible takes no value");
    } else {
        throw std::invalid_argument("fault '" + spec + "': unknown kind '" + kind +
                                    "' (loss, delay, silent, kill, garbage, implausible)");
    }
    return f;
}

std::string describe_faults(const std::vector<Fault>& faults)
{
    std::string s;
    for (const Fault& f : faults) {
        if (!s.empty()) s += ";";
        s += f.text;
    }
    return s;
}

}  // namespace flockbench
