/* Unit tests of the host layer (flock::host): parsing, clocks, stop flag, channels, table files,
 * the LCM length check. */
#include <math.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "flock/host/angle.h"
#include "flock/host/channels.h"
#include "flock/host/clock.h"
#include "flock/host/exit.h"
#include "flock/host/lcm_wire.h"
#include "flock/host/machine.h"
#include "flock/host/parse.h"
#include "flock/host/stop.h"
#include "flock/host/table_file.h"

static const char *g_work;       /* scratch directory */
static const char *g_tiny_table; /* a valid table made by flockgen */

static void test_parse_double(void **state)
{
    double v = -7.0;
    (void)state;
    assert_int_equal(host_parse_double("2.5", 0.0, 10.0, &v), HOST_PARSE_OK);
    assert_true(v == 2.5);
    assert_int_equal(host_parse_double("-1e-3", -1.0, 1.0, &v), HOST_PARSE_OK);
    assert_true(v == -1e-3);
    assert_int_equal(host_parse_double("10", 0.0, 10.0, &v), HOST_PARSE_OK); /* bounds inclusive */
    v = -7.0;
    assert_int_equal(host_parse_double("", 0.0, 10.0, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_double(NULL, 0.0, 10.0, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_double("abc", 0.0, 10.0, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_double("1x", 0.0, 10.0, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_double("1 ", 0.0, 10.0, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_double(" 1", 0.0, 10.0, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_double("nan", -1e300, 1e300, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_double("inf", -1e300, 1e300, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_double("1e400", -1e300, 1e300, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_double("-1e400", -1e300, 1e300, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_double("10.5", 0.0, 10.0, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_double("-0.1", 0.0, 10.0, &v), HOST_PARSE_RANGE);
    assert_true(v == -7.0); /* untouched on every error */
}

static void test_parse_int64(void **state)
{
    int64_t v = 42;
    (void)state;
    assert_int_equal(host_parse_int64("-12", -100, 100, &v), HOST_PARSE_OK);
    assert_true(v == -12);
    assert_int_equal(host_parse_int64("9223372036854775807", INT64_MIN, INT64_MAX, &v), HOST_PARSE_OK);
    assert_true(v == INT64_MAX);
    v = 42;
    assert_int_equal(host_parse_int64("9223372036854775808", INT64_MIN, INT64_MAX, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_int64("-9223372036854775809", INT64_MIN, INT64_MAX, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_int64("101", -100, 100, &v), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_int64("1.5", -100, 100, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_int64("0x10", -100, 100, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_int64("", -100, 100, &v), HOST_PARSE_SYNTAX);
    assert_int_equal(host_parse_int64("+", -100, 100, &v), HOST_PARSE_SYNTAX);
    assert_true(v == 42);
}

static void test_seconds_to_us(void **state)
{
    int64_t us = 5;
    (void)state;
    assert_int_equal(host_seconds_to_us(1.5, &us), HOST_PARSE_OK);
    assert_true(us == 1500000);
    assert_int_equal(host_seconds_to_us(2.3, &us), HOST_PARSE_OK); /* 2299999.9999999995 rounds to 2300000 */
    assert_true(us == 2300000);
    assert_int_equal(host_seconds_to_us(-0.25, &us), HOST_PARSE_OK);
    assert_true(us == -250000);
    assert_int_equal(host_seconds_to_us(9.2e12, &us), HOST_PARSE_OK); /* 9.2e18 us: fits */
    us = 5;
    assert_int_equal(host_seconds_to_us(9.3e12, &us), HOST_PARSE_RANGE); /* 9.3e18 > INT64_MAX */
    assert_int_equal(host_seconds_to_us(-9.3e12, &us), HOST_PARSE_RANGE);
    assert_int_equal(host_seconds_to_us(1e300, &us), HOST_PARSE_RANGE);
    assert_int_equal(host_seconds_to_us(NAN, &us), HOST_PARSE_RANGE);
    assert_true(us == 5);
    assert_int_equal(host_parse_seconds_us("6", 0.0, 3600.0, &us), HOST_PARSE_OK);
    assert_true(us == 6000000);
    assert_int_equal(host_parse_seconds_us("1e13", 0.0, 1e300, &us), HOST_PARSE_RANGE);
    assert_int_equal(host_parse_seconds_us("5s", 0.0, 3600.0, &us), HOST_PARSE_SYNTAX);
}

/* The one refusal line, read back from stderr redirected to a file. */
static void test_option_error_line(void **state)
{
    char path[512], line[256] = "", extra[8];
    FILE *f;
    int saved, rc;
    (void)state;
    snprintf(path, sizeof path, "%s/stderr.txt", g_work);
    fflush(stderr);
    saved = dup(fileno(stderr));
    assert_non_null(freopen(path, "w", stderr));
    rc = host_option_error("flock-x", "--step-s", "9000", HOST_PARSE_RANGE, 0.0, 3600.0);
    host_option_error("flock-x", "--id", "a", HOST_PARSE_SYNTAX, 0.0, 1.0);
    fflush(stderr);
    dup2(saved, fileno(stderr));
    close(saved);
    assert_int_equal(rc, HOST_EXIT_USAGE);
    f = fopen(path, "r");
    assert_non_null(f);
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "flock-x: --step-s: '9000' is out of range (0 .. 3600)\n");
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "flock-x: --id: 'a' is not a number\n");
    assert_null(fgets(extra, sizeof extra, f));
    fclose(f);
}

static void test_clocks(void **state)
{
    const int64_t m0 = host_mono_us();
    const int64_t w = host_wall_us();
    (void)state;
    assert_true(w > INT64_C(1577836800) * 1000000); /* after 2020-01-01 */
    assert_true(host_mono_us() >= m0);
}

static void test_stop_flag(void **state)
{
    (void)state;
    assert_int_equal(host_stop_on_signals(), 0);
    assert_int_equal(host_stop_requested(), 0);
    raise(SIGTERM);
    assert_int_equal(host_stop_requested(), 1);
    signal(SIGTERM, SIG_DFL);
}

static void test_channels(void **state)
{
    char ch[HOST_CHANNEL_BYTES];
    char small[8];
    int32_t id = -1;
    (void)state;
    assert_int_equal(host_channel(ch, sizeof ch, HOST_CH_STATE, 3), 0);
    assert_string_equal(ch, "FLOCK_STATE_3");
    assert_int_equal(host_channel(ch, sizeof ch, HOST_CH_SECURITY, 2147483647), 0);
    assert_string_equal(ch, "FLOCK_SECURITY_2147483647");
    assert_int_equal(host_channel(small, sizeof small, HOST_CH_CMD, 12), -1);
    assert_string_equal(small, "");
    assert_int_equal(host_channel_id("FLOCK_CMD_12", HOST_CH_CMD, &id), 1);
    assert_int_equal(id, 12);
    assert_int_equal(host_channel_id("FLOCK_CMD_0", HOST_CH_CMD, &id), 1);
    assert_int_equal(id, 0);
    id = -1;
    assert_int_equal(host_channel_id("FLOCK_CMD_", HOST_CH_CMD, &id), 0);
    assert_int_equal(host_channel_id("FLOCK_CMD_01", HOST_CH_CMD, &id), 0);
    assert_int_equal(host_channel_id("FLOCK_CMD_1x", HOST_CH_CMD, &id), 0);
    assert_int_equal(host_channel_id("FLOCK_CMD_-1", HOST_CH_CMD, &id), 0);
    assert_int_equal(host_channel_id("FLOCK_CMD_2147483648", HOST_CH_CMD, &id), 0);
    assert_int_equal(host_channel_id("FLOCK_STATE_1", HOST_CH_CMD, &id), 0);
    assert_int_equal(id, -1);
    assert_true(host_lcm_url_is_contained(HOST_LCM_URL_CONTAINED));
    assert_true(host_lcm_url_is_contained("memq://"));
    assert_true(host_lcm_url_is_contained("udpm://239.255.76.67:7667?recv_buf_size=2097152&ttl=0"));
    assert_false(host_lcm_url_is_contained("udpm://239.255.76.67:7667"));
    assert_false(host_lcm_url_is_contained("udpm://239.255.76.67:7667?ttl=1"));
    assert_false(host_lcm_url_is_contained("udpm://239.255.76.67:7667?ttl=01"));
    assert_false(host_lcm_url_is_contained(NULL));
}

static void test_angles(void **state)
{
    (void)state;
    assert_true(HOST_PI == 3.14159265358979323846);
    assert_true(FLOCK_PI_F == 3.14159265358979323846f); /* the float constant is the same pi */
    assert_true(FLOCK_TWO_PI_F == 6.28318530717958647692f);
    assert_true(host_deg_to_rad(180.0) == HOST_PI);
    assert_true(host_rad_to_deg(HOST_PI) == 180.0);
    assert_true(host_wrap_180(190.0) == -170.0);
    assert_true(host_wrap_180(-180.0) == -180.0);
    assert_true(host_wrap_180(180.0) == -180.0);
    assert_true(host_wrap_180(-540.5) == 179.5);
    assert_true(fabs(host_wrap_pi(3.0 * HOST_PI / 2.0) + HOST_PI / 2.0) < 1e-12);
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

static void test_table_load(void **state)
{
    host_table_file_t t;
    char err[512] = "", path[512];
    static const char junk[] = "definitely not a flock table, but long enough to be read";
    (void)state;

    assert_int_equal(host_table_load(&t, g_tiny_table, err, sizeof err), HOST_EXIT_OK);
    assert_true(t.size > 0);
    assert_int_equal(t.table.grid.axis[FLOCK_Z1].count > 0, 1);
    host_table_free(&t);
    assert_null(t.bytes);

    snprintf(path, sizeof path, "%s/missing.flkt", g_work);
    assert_int_equal(host_table_load(&t, path, err, sizeof err), HOST_EXIT_BAD_INPUT);
    assert_non_null(strstr(err, path));
    assert_non_null(strstr(err, "No such file"));
    assert_null(t.bytes);

    snprintf(path, sizeof path, "%s/junk.flkt", g_work);
    write_bytes(path, junk, sizeof junk);
    assert_int_equal(host_table_load(&t, path, err, sizeof err), HOST_EXIT_BAD_INPUT);
    assert_non_null(strstr(err, "not a usable policy table"));
    assert_null(t.bytes);

    snprintf(path, sizeof path, "%s/empty.flkt", g_work);
    write_bytes(path, "", 0);
    assert_int_equal(host_table_load(&t, path, err, sizeof err), HOST_EXIT_BAD_INPUT);

    assert_int_equal(host_table_load(&t, g_work, err, sizeof err), HOST_EXIT_BAD_INPUT); /* a directory */
    assert_non_null(strstr(err, "not a regular file"));
}

static void test_read_file_limit(void **state)
{
    uint8_t *bytes = NULL;
    size_t size = 0;
    char err[512] = "", path[512];
    (void)state;
    snprintf(path, sizeof path, "%s/ten.bin", g_work);
    write_bytes(path, "0123456789", 10);
    assert_int_equal(host_read_file(path, 10, &bytes, &size, err, sizeof err), 0);
    assert_int_equal(size, 10);
    assert_memory_equal(bytes, "0123456789", 10);
    free(bytes);
    assert_int_equal(host_read_file(path, 9, &bytes, &size, err, sizeof err), -1);
    assert_null(bytes);
    assert_non_null(strstr(err, "more than the 9 accepted"));
}

static void put32(uint8_t *p, int32_t v)
{
    const uint32_t u = (uint32_t)v;
    p[0] = (uint8_t)(u >> 24);
    p[1] = (uint8_t)(u >> 16);
    p[2] = (uint8_t)(u >> 8);
    p[3] = (uint8_t)u;
}

/* host_lcm_wire_ok: a string and variable arrays whose lengths fit the message pass; every
 * length that does not (beyond the end, zero, negative, no NUL, a count over the limit) and
 * a message shorter than its fields are refused. Schema "8s" = int64, string; "n4ab" = a count,
 * an int32, an int32 array and a byte array of that count. */
static void test_lcm_wire(void **state)
{
    uint8_t m[64];
    (void)state;
    memset(m, 0, sizeof m);
    put32(m + 16, 3); /* after the fingerprint (8) and the int64 (8): "hi\0" */
    memcpy(m + 20, "hi", 3);
    assert_true(host_lcm_wire_ok(m, 23, "8s"));
    assert_true(host_lcm_wire_ok(m, 30, "8s")); /* trailing bytes: the decoder's count says */
    assert_false(host_lcm_wire_ok(m, 22, "8s"));     /* the string runs past the end */
    put32(m + 16, 0);
    assert_false(host_lcm_wire_ok(m, 23, "8s"));
    put32(m + 16, -5);
    assert_false(host_lcm_wire_ok(m, 23, "8s"));
    put32(m + 16, 3);
    m[22] = 'x'; /* no NUL last */
    assert_false(host_lcm_wire_ok(m, 23, "8s"));
    assert_false(host_lcm_wire_ok(m, 7, ""));         /* shorter than the fingerprint */
    assert_true(host_lcm_wire_ok(m, 8, ""));
    assert_false(host_lcm_wire_ok(m, 23, "8z"));      /* a code it does not know */
    assert_false(host_lcm_wire_ok(m, 23, "a"));       /* an array before its count */

    memset(m, 0, sizeof m);
    put32(m + 8, 2); /* count 2: int32, then 2 int32 and 2 bytes = 8 + 4 + 4 + 8 + 2 */
    assert_true(host_lcm_wire_ok(m, 26, "n4ab"));
    assert_false(host_lcm_wire_ok(m, 25, "n4ab"));
    put32(m + 8, 0);
    assert_false(host_lcm_wire_ok(m, 26, "n4ab"));
    put32(m + 8, -1);
    assert_false(host_lcm_wire_ok(m, 26, "n4ab"));
    put32(m + 8, HOST_LCM_MAX_COUNT + 1);
    assert_false(host_lcm_wire_ok(m, sizeof m, "n4ab"));
    assert_false(host_lcm_wire_ok(NULL, 26, "n4ab"));
}

/* The first line of /proc/cpuinfo that starts with KEY, in line[n]; 0 when there is none. */
static int cpuinfo_line(const char *key, char *line, size_t n)
{
    FILE *fp = fopen("/proc/cpuinfo", "r");
    int found = 0;
    while (fp != NULL && !found && fgets(line, (int)n, fp) != NULL) found = strncmp(line, key, strlen(key)) == 0;
    if (fp != NULL) fclose(fp);
    return found;
}

/* host_cpu_model / host_cpu_has_flag against /proc/cpuinfo read here: the model is the
 * "model name" line's value, cut to the buffer; a flag is a whole word of the "flags" line
 * (its first and last word are found; a longer or shorter word, or none, is not). */
static void test_machine(void **state)
{
    static char line[8192];
    char model[256], tiny[4], word[64], longer[80];
    (void)state;
    host_cpu_model(model, sizeof model);
    assert_true(model[0] != '\0');
    assert_null(strchr(model, '\n'));
    if (cpuinfo_line("model name", line, sizeof line)) assert_non_null(strstr(line, model));
    host_cpu_model(tiny, sizeof tiny);
    assert_int_equal(strlen(tiny), 3);
    assert_false(host_cpu_has_flag(""));
    assert_false(host_cpu_has_flag("no_such_flag_of_any_cpu"));
    if (!cpuinfo_line("flags", line, sizeof line)) return; /* not x86: no "flags" line */
    assert_int_equal(sscanf(strchr(line, ':') + 1, "%63s", word), 1);
    assert_true(host_cpu_has_flag(word));
    snprintf(longer, sizeof longer, "%sx", word);
    assert_false(host_cpu_has_flag(longer));
    if (strlen(word) > 1) {
        word[strlen(word) - 1] = '\0';
        assert_false(host_cpu_has_flag(word));
    }
    line[strcspn(line, "\n")] = '\0';
    assert_true(host_cpu_has_flag(strrchr(line, ' ') + 1));
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_double),   cmocka_unit_test(test_parse_int64),
        cmocka_unit_test(test_seconds_to_us),  cmocka_unit_test(test_option_error_line),
        cmocka_unit_test(test_clocks),         cmocka_unit_test(test_stop_flag),
        cmocka_unit_test(test_channels),       cmocka_unit_test(test_angles),
        cmocka_unit_test(test_table_load),     cmocka_unit_test(test_read_file_limit),
        cmocka_unit_test(test_lcm_wire),       cmocka_unit_test(test_machine),
    };
    if (argc != 3) {
        fprintf(stderr, "usage: test_host WORK_DIR TINY_TABLE\n");
        return 2;
    }
    g_work = argv[1];
    g_tiny_table = argv[2];
    return cmocka_run_group_tests(tests, NULL, NULL);
}
