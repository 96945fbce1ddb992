// roll_data.cpp - roll-response data, the synthetic roll loop, HDF5 I/O.
#include "flockgen/roll_data.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "flock/model.h"
#include "flockgen/error.hpp"
#include "flockgen/rng.hpp"
#include "h5util.hpp"

namespace flockgen {

namespace {
constexpr double kDeg = FLOCK_PI / 180.0;
const char* const kFamilyNames[3] = {"decrease", "hold", "increase"};
}  // namespace

const char* family_name(Family f) { return kFamilyNames[static_cast<int>(f)]; }

RollData::RollData(double dt_s, uint32_t samples) : dt_s_(dt_s), samples_(samples) {}

void RollData::add(Family f, const double* e_rad)
{
    auto& v = data_[static_cast<int>(f)];
    v.insert(v.end(), e_rad, e_rad + samples_);
}

void RollData::validate(double expected_step_s, const std::string& origin) const
{
    if (!(dt_s_ > 0) || !std::isfinite(dt_s_)) throw Error(origin + ": dt_s must be > 0");
    if (samples_ < 2) throw Error(origin + ": need at least 2 samples per trajectory");
    if (std::fabs(step_s() - expected_step_s) > 1e-9 * expected_step_s)
        throw Error(origin + ": trajectories span " + std::to_string(step_s()) + " s but the step is " +
                    std::to_string(expected_step_s) + " s");
    for (int f = 0; f < 3; ++f) {
        const auto& v = data_[f];
        if (v.empty()) throw Error(origin + ": family '" + kFamilyNames[f] + "' has no trajectories");
        for (size_t i = 0; i < v.size(); ++i) {
            if (!std::isfinite(v[i]))
                throw Error(origin + ": non-finite value in /" + kFamilyNames[f] + " at [" +
                            std::to_string(i / samples_) + "][" + std::to_string(i % samples_) + "]");
            if (std::fabs(v[i]) >= 0.5 * FLOCK_PI)
                throw Error(origin + ": |e| >= 90 deg in /" + kFamilyNames[f] + " at [" +
                            std::to_string(i / samples_) + "][" + std::to_string(i % samples_) + "]");
        }
    }
}

void SyntheticRollParams::validate(double step_s) const
{
    auto pos = [](double v) { return std::isfinite(v) && v > 0; };
    if (!pos(natural_frequency_rad_s)) throw Error("roll.synthetic.natural_frequency_rad_s must be > 0");
    if (!pos(damping_ratio)) throw Error("roll.synthetic.damping_ratio must be > 0");
    if (!pos(rate_limit_deg_s)) throw Error("roll.synthetic.rate_limit_deg_s must be > 0");
    if (!std::isfinite(gust_sigma_deg_s2) || gust_sigma_deg_s2 < 0)
        throw Error("roll.synthetic.gust_sigma_deg_s2 must be >= 0");
    if (!pos(gust_tau_s)) throw Error("roll.synthetic.gust_tau_s must be > 0");
    if (!pos(sample_dt_s)) throw Error("roll.synthetic.sample_dt_s must be > 0");
    const double n = step_s / sample_dt_s;
    if (std::fabs(n - std::round(n)) > 1e-6 || n < 1 || n > 100000)
        throw Error("roll.synthetic.sample_dt_s must divide the step (" + std::to_string(step_s) + " s)");
    if (substeps < 1 || substeps > 10000) throw Error("roll.synthetic.substeps must be in [1, 10000]");
    if (windows < 30 || windows > 10000000) throw Error("roll.synthetic.windows must be in [30, 1e7]");
}

RollData SyntheticRollModel::collect(const std::vector<double>& commands_rad, double step_s, uint64_t seed) const
{
    p_.validate(step_s);
    if (commands_rad.empty()) throw Error("roll model: empty command set");
    const uint32_t per_step = static_cast<uint32_t>(std::lround(step_s / p_.sample_dt_s));
    RollData out(p_.sample_dt_s, per_step + 1);
    out.source = "flockgen synthetic roll loop (second order, rate limit, OU gust)";
    Rng rng(seed);
    const double wn = p_.natural_frequency_rad_s, zeta = p_.damping_ratio;
    const double rate_max = p_.rate_limit_deg_s * kDeg;
    const double h = p_.sample_dt_s / p_.substeps;
    const double decay = std::exp(-h / p_.gust_tau_s);
    const double gust_kick = p_.gust_sigma_deg_s2 * kDeg * std::sqrt(1.0 - decay * decay);
    // Start wings level (the command nearest 0), gust from its stationary law.
    size_t c = 0;
    for (size_t i = 1; i < commands_rad.size(); ++i)
        if (std::fabs(commands_rad[i]) < std::fabs(commands_rad[c])) c = i;
    double phi = commands_rad[c], rate = 0.0, gust = p_.gust_sigma_deg_s2 * kDeg * rng.normal();
    const uint32_t burn_in = 5;
    std::vector<double> e(per_step + 1);
    for (uint32_t w = 0; w < p_.windows + burn_in; ++w) {
        // Next setpoint uniformly from U(r) clipped to the set.
        int lo = c > 0 ? -1 : 0, hi = c + 1 < commands_rad.size() ? 1 : 0;
        const int change = lo + static_cast<int>(rng.index(static_cast<uint64_t>(hi - lo + 1)));
        c = static_cast<size_t>(static_cast<int>(c) + change);
        const double r = commands_rad[c];
        for (uint32_t j = 0; j <= per_step; ++j) {
            e[j] = phi - r;
            if (j == per_step) break;
            for (uint32_t s = 0; s < p_.substeps; ++s) {
                const double acc = wn * wn * (r - phi) - 2.0 * zeta * wn * rate + gust;
                rate += h * acc;
                if (rate > rate_max) rate = rate_max;
                if (rate < -rate_max) rate = -rate_max;
                phi += h * rate;
                gust = gust * decay + gust_kick * rng.normal();
            }
        }
        if (w >= burn_in) out.add(family_of_offset(change), e.data());
    }
    return out;
}

RollData read_roll_data(const std::string& path, double expected_step_s)
{
    h5::quiet();
    const std::string origin = "roll data '" + path + "'";
    if (H5Fis_hdf5(path.c_str()) <= 0) {
        FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) throw Error::bad_input(origin + ": cannot open for reading");
        std::fclose(f);
        throw Error::bad_input(origin + ": not an HDF5 file");
    }
    h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (!file.valid()) throw Error::bad_input(origin + ": cannot open as HDF5");
    try {
        if (h5::has_attr(file, "format") && h5::read_attr_string(file, "format") != "flock-roll")
            throw Error("attribute format is not \"flock-roll\"");
        if (h5::has_attr(file, "format_version") && h5::read_attr_u64(file, "format_version") != 1)
            throw Error("unsupported format_version (this reader knows 1)");
        const double dt = h5::read_attr_f64(file, "dt_s");
        if (!(dt > 0) || !std::isfinite(dt)) throw Error("attribute dt_s must be > 0");
        RollData out;
        uint32_t samples = 0;
        std::vector<std::vector<double>> fam(3);
        for (int f = 0; f < 3; ++f) {
            const std::string name = kFamilyNames[f];
            if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) throw Error("dataset /" + name + " missing");
            h5::Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT));
            if (!d.valid()) throw Error("/" + name + " is not a dataset");
            h5::Handle t(H5Dget_type(d));
            if (H5Tget_class(t) != H5T_FLOAT) throw Error("dataset /" + name + " must hold floating-point values");
            const auto dims = h5::dataset_dims(d);
            if (dims.size() != 2)
                throw Error("dataset /" + name + " must be 2-D [trajectories, samples] (rank " +
                            std::to_string(dims.size()) + ")");
            if (dims[0] < 1 || dims[1] < 2)
                throw Error("dataset /" + name + " must have >= 1 trajectory of >= 2 samples");
            if (dims[0] > 100000000ull / dims[1]) throw Error("dataset /" + name + " is too large");
            if (f == 0) samples = static_cast<uint32_t>(dims[1]);
            if (dims[1] != samples)
                throw Error("dataset /" + name + " has " + std::to_string(dims[1]) + " samples per trajectory, /" +
                            kFamilyNames[0] + " has " + std::to_string(samples));
            fam[f].resize(static_cast<size_t>(dims[0] * dims[1]));
            if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, fam[f].data()) < 0)
                throw Error("cannot read dataset /" + name);
        }
        out = RollData(dt, samples);
        if (h5::has_attr(file, "source")) out.source = h5::read_attr_string(file, "source");
        for (int f = 0; f < 3; ++f)
            for (size_t j = 0; j < fam[f].size() / samples; ++j)
                out.add(static_cast<Family>(f), fam[f].data() + j * samples);
        out.validate(expected_step_s, origin);
        return out;
    } catch (const Error& e) {
        const std::string w = e.what();
        throw Error::bad_input(w.rfind(origin, 0) == 0 ? w : origin + ": " + w);
    }
}

RollData parse_roll_text(const std::string& text, double dt_s, const std::string& origin)
{
    if (!(dt_s > 0) || !std::isfinite(dt_s)) throw Error::usage("roll data: dt_s must be > 0");
    std::array<std::vector<double>, 3> fam;
    std::size_t samples = 0, at = 0, line = 0;
    auto refuse = [&](const std::string& what) {
        throw Error::bad_input(origin + " line " + std::to_string(line) + ": " + what);
    };
    while (at < text.size()) {
        ++line;
        std::size_t end = text.find('\n', at);
        if (end == std::string::npos) end = text.size();
        std::istringstream row(text.substr(at, end - at));
        at = end + 1;
        std::string name, word;
        if (!(row >> name) || name[0] == '#') continue;
        int f = 0;
        while (f < 3 && name != kFamilyNames[f]) ++f;
        if (f == 3) refuse("'" + name.substr(0, 40) + "' is not a family (decrease, hold, increase)");
        std::size_t n = 0;
        while (row >> word) {
            char* stop = nullptr;
            errno = 0;
            const double v = std::strtod(word.c_str(), &stop);
            if (*stop != '\0' || errno == ERANGE || !std::isfinite(v))
                refuse("value " + std::to_string(n) + " '" + word.substr(0, 40) + "' is not a finite number");
            fam[f].push_back(v);
            ++n;
        }
        if (samples == 0) samples = n;
        if (n < 2 || n != samples)
            refuse(std::to_string(n) + " values, " + (n < 2 ? "need at least 2" : "the first line has " + std::to_string(samples)));
        if (fam[f].size() > 100000000u) refuse("too many values");
    }
    if (samples == 0) throw Error::bad_input(origin + ": no trajectories");
    RollData out(dt_s, static_cast<uint32_t>(samples));
    for (int f = 0; f < 3; ++f)
        for (std::size_t j = 0; j < fam[f].size(); j += samples) out.add(static_cast<Family>(f), fam[f].data() + j);
    try {
        out.validate(out.step_s(), origin);
    } catch (const Error& e) {
        throw Error::bad_input(e.what());
    }
    return out;
}

void write_roll_data(const std::string& path, const RollData& data, RollStringPad pad)
{
    const H5T_str_t strpad = pad == RollStringPad::null_padded ? H5T_STR_NULLPAD : H5T_STR_NULLTERM;
    h5::quiet();
    AtomicPath out(path);
    try {
        h5::Handle fcpl = h5::file_create_plist();
        h5::Handle file(H5Fcreate(out.temp().c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT));
        if (!file.valid()) throw Error("cannot create '" + path + "'");
        h5::attr_string(file, "format", "flock-roll", strpad);
        h5::attr_u32(file, "format_version", 1);
        h5::attr_f64(file, "dt_s", data.dt_s());
        h5::attr_f64(file, "step_s", data.step_s());
        h5::attr_string(file, "units", "rad", strpad);
        h5::attr_string(file, "source", data.source, strpad);
        for (int f = 0; f < 3; ++f) {
            const Family fam = static_cast<Family>(f);
            const std::vector<hsize_t> dims = {data.count(fam), data.samples()};
            h5::write_dataset(file, kFamilyNames[f], H5T_NATIVE_DOUBLE, dims, data.values(fam).data());
        }
        if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) throw Error("cannot write '" + path + "'");
    } catch (const Error& e) {
        throw Error::io(e.what());  // every step above writes the output
    }
    out.commit();
}

}  // namespace flockgen
