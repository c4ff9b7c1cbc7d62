/* cpg-fitness and cpg-pso as commands: bad input gives exit status 2 with a message
 * naming the problem and leaves an existing header untouched; the emitted header
 * compiles under the firmware's strict flags and round-trips its values; runs are
 * reproducible across thread counts. Run from the repository root. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <utime.h>

#ifndef HT_BIN
#define HT_BIN "build/host_tools"
#endif
#ifndef HT_CC
#define HT_CC "cc"
#endif

static char g_dir[256];
static const char SENTINEL[] = "/* an existing header that must survive */\n";

/* Runs cmd (stdout+stderr captured into out); returns the exit status. */
static int run(const char *cmd, char *out, size_t outlen)
{
    char full[4096];
    FILE *p;
    size_t n = 0;
    int st;
    snprintf(full, sizeof full, "%s 2>&1", cmd);
    p = popen(full, "r");
    assert_non_null(p);
    if (out != NULL) {
        n = fread(out, 1, outlen - 1, p);
        out[n] = '\0';
    } else {
        char sink[4096];
        while (fread(sink, 1, sizeof sink, p) > 0) {
        }
    }
    st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static size_t read_file(const char *path, char *buf, size_t len)
{
    FILE *f = fopen(path, "r");
    size_t n;
    assert_non_null(f);
    n = fread(buf, 1, len - 1, f);
    buf[n] = '\0';
    fclose(f);
    return n;
}

static int count_tmp_files(void)
{
    DIR *d = opendir(g_dir);
    struct dirent *e;
    int n = 0;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        if (strstr(e->d_name, ".tmp.") != NULL) {
            n++;
        }
    }
    closedir(d);
    return n;
}

static int setup(void **state)
{
    (void)state;
    snprintf(g_dir, sizeof g_dir, "/tmp/ht_tools_test_XXXXXX");
    return mkdtemp(g_dir) == NULL ? -1 : 0;
}

static int teardown(void **state)
{
    char cmd[512];
    (void)state;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* cmd must exit 2, print a message containing `needle`, and leave the header alone. */
static void expect_bad(const char *args, const char *needle)
{
    char cmd[2048], out[8192], hdr[1024], after[4096];
    int st;
    snprintf(hdr, sizeof hdr, "%s/cpg_params.h", g_dir);
    write_file(hdr, SENTINEL);
    snprintf(cmd, sizeof cmd, "%s/%s", HT_BIN, args);
    /* %H in args stands for the header path */
    {
        char *h = strstr(cmd, "%H");
        if (h != NULL) {
            char tail[2048];
            snprintf(tail, sizeof tail, "%s", h + 2);
            snprintf(h, sizeof cmd - (size_t)(h - cmd), "%s%s", hdr, tail);
        }
    }
    st = run(cmd, out, sizeof out);
    if (st != 2 || strstr(out, needle) == NULL || strstr(out, "error") == NULL) {
        print_error("'%s': status %d, output '%s' (want 2 and '%s')\n", cmd, st, out, needle);
        fail();
    }
    read_file(hdr, after, sizeof after);
    assert_string_equal(after, SENTINEL);
    assert_int_equal(count_tmp_files(), 0);
}

static void test_fitness_bad_input(void **state)
{
    (void)state;
    expect_bad("cpg-fitness --params 3.1x,0.42,9.3,9.3,-3", "malformed");
    expect_bad("cpg-fitness --params 3.1,0.42,9.3", "has 3 values, want 5");
    expect_bad("cpg-fitness --params 1,2,3,4,5,6", "has 6 values, want 5");
    expect_bad("cpg-fitness 3.1 0.42 9.3 9.3", "got 4 parameter values, want 5");
    expect_bad("cpg-fitness 3.1 0.42 nan 9.3 -3", "malformed number 'nan'");
    expect_bad("cpg-fitness --fitness nope --published", "unknown fitness 'nope'");
    expect_bad("cpg-fitness", "no parameter vector");
    expect_bad("cpg-fitness --published --slope-factor -1", "--slope-factor must be positive");
    expect_bad("cpg-fitness --published --trace /nonexistent_dir/x.csv", "cannot write");
    expect_bad("cpg-fitness --published --bogus 1", "unknown option '--bogus'");
}

static void test_pso_bad_input(void **state)
{
    (void)state;
    expect_bad("cpg-pso --quiet --particles 0 --out %H", "--particles must be at least 1");
    expect_bad("cpg-pso --quiet --iterations 0 --out %H", "--iterations must be at least 1");
    expect_bad("cpg-pso --quiet --particles 1e3 --out %H", "malformed integer '1e3'");
    expect_bad("cpg-pso --quiet --lo 5,0.01,-20,0.01,-10 --hi 1,10,20,20,10 --out %H",
               "Tu min 5 > max 1");
    expect_bad("cpg-pso --quiet --lo 0.01,0.01,-20 --out %H", "has 3 values, want 5");
    expect_bad("cpg-pso --quiet --hi 10,10,20,20,abc --out %H", "malformed number");
    expect_bad("cpg-pso --quiet --fitness nope --out %H", "unknown fitness 'nope'");
    expect_bad("cpg-pso --quiet --seed -3 --out %H", "--seed: malformed");
    expect_bad("cpg-pso --quiet --w 0.7.2 --out %H", "--w: malformed number");
    expect_bad("cpg-pso --quiet --threads 0 --out %H", "--threads must be");
    expect_bad("cpg-pso --quiet --vmax 0 --out %H", "velocity clamp");
    expect_bad("cpg-pso --quiet --designed maybe --out %H", "unknown choice 'maybe'");
    expect_bad("cpg-pso --quiet --tau nan --out %H", "--tau: malformed number");
    expect_bad("cpg-pso --quiet --particles 4 --iterations 2 --out /nonexistent_dir/p.h",
               "cannot write");
    expect_bad("cpg-pso --quiet --particles 4 --iterations 2 --out /tmp", "cannot write");
    expect_bad("cpg-pso --quiet --particles 4 --iterations 2 --csv /nonexistent_dir/c.csv "
               "--out %H", "--csv: cannot write");
    expect_bad("cpg-pso --quiet --out", "needs a value");
    expect_bad("cpg-pso --quiet --neighbours -1 --out %H", "--neighbours must be 0");
    expect_bad("cpg-pso --quiet --restarts 0 --out %H", "--restarts must be at least 1");
    expect_bad("cpg-pso --quiet --goal x --out %H", "--goal: malformed number");
}

/* The firmware rejects non-positive time constants (cpg_params_valid); the reference
 * fitness scores them, which the tools do only behind --allow-negative-tau (issue 10). */
static void test_negative_tau(void **state)
{
    char cmd[1024], out[8192];
    (void)state;
    expect_bad("cpg-fitness -0.3 0.424391 9.28835 9.31659 -2.99902",
               "rejects negative time constants");
    expect_bad("cpg-fitness --fitness corr 3.10412 -0.4 9.28835 9.31659 -2.99902",
               "rejects negative time constants");
    expect_bad("cpg-pso --quiet --lo -1,0.01,-20,0.01,-10 --out %H",
               "Tu min -1: the firmware rejects non-positive time constants");
    expect_bad("cpg-pso --quiet --lo 0.01,0,-20,0.01,-10 --out %H", "Tv min 0");
    snprintf(cmd, sizeof cmd, "%s/cpg-fitness --allow-negative-tau --json -0.3 0.424391 9.28835 "
             "9.31659 -2.99902", HT_BIN);
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_non_null(strstr(out, "\"fitness\""));
}

/* An unchanged header is not rewritten (make params reran every simulation): its time
 * stamp stays; a changed one is replaced. */
static void test_unchanged_header_kept(void **state)
{
    char cmd[2048], h[512];
    struct stat st;
    struct utimbuf old = { 1000000, 1000000 };
    (void)state;
    snprintf(h, sizeof h, "%s/same.h", g_dir);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --particles 10 --iterations 5 --seed 3 --out %s",
             HT_BIN, h);
    assert_int_equal(run(cmd, NULL, 0), 0);
    assert_int_equal(utime(h, &old), 0);
    assert_int_equal(run(cmd, NULL, 0), 0);
    assert_int_equal(stat(h, &st), 0);
    assert_true(st.st_mtime == 1000000);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --particles 10 --iterations 5 --seed 4 --out %s",
             HT_BIN, h);
    assert_int_equal(run(cmd, NULL, 0), 0);
    assert_int_equal(stat(h, &st), 0);
    assert_true(st.st_mtime != 1000000);
    assert_int_equal(count_tmp_files(), 0);
}

/* SIGINT (or SIGTERM) during a search leaves no temporary file and exits 128 + signal. */
static void test_interrupted_search(void **state)
{
    char csv[512], bin[512];
    int sigs[2] = { SIGINT, SIGTERM };
    int i;
    (void)state;
    snprintf(csv, sizeof csv, "%s/conv.csv", g_dir);
    snprintf(bin, sizeof bin, "%s/cpg-pso", HT_BIN);
    for (i = 0; i < 2; i++) {
        const struct timespec wait = { 0, 300000000L };
        int st;
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            execl(bin, bin, "--quiet", "--particles", "64", "--iterations", "1000000", "--csv", csv,
                  (char *)NULL);
            _exit(127);
        }
        nanosleep(&wait, NULL);
        assert_int_equal(kill(pid, sigs[i]), 0);
        assert_int_equal(waitpid(pid, &st, 0), pid);
        assert_true(WIFEXITED(st));
        assert_int_equal(WEXITSTATUS(st), 128 + sigs[i]);
        assert_int_equal(count_tmp_files(), 0);
        assert_int_equal(access(csv, F_OK), -1);
    }
}

static double json_num(const char *json, const char *key)
{
    char k[64];
    const char *p;
    snprintf(k, sizeof k, "\"%s\": ", key);
    p = strstr(json, k);
    assert_non_null(p);
    return strtod(p + strlen(k), NULL);
}

static void test_header_round_trip(void **state)
{
    char cmd[4096], json[8192], out[8192], hdr[512], src[512], exe[512], text[16384];
    int st;
    (void)state;
    snprintf(hdr, sizeof hdr, "%s/cpg_params.h", g_dir);
    write_file(hdr, SENTINEL);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --json --particles 16 --iterations 30 "
             "--seed 3 --designed pso --out %s", HT_BIN, hdr);
    st = run(cmd, json, sizeof json);
    assert_int_equal(st, 0);
    assert_int_equal(count_tmp_files(), 0);
    read_file(hdr, text, sizeof text);
    assert_non_null(strstr(text, "GENERATED FILE"));
    assert_non_null(strstr(text, "seed: 3"));
    assert_non_null(strstr(text, "fitness=pulse particles=16 iterations=30"));
    assert_non_null(strstr(text, "#define CPG_PARAMS_DT_US 10000"));

    /* a tiny program under the firmware's flags: prints what the header holds and
     * checks the normalisation peak against the firmware's own computation */
    snprintf(src, sizeof src, "%s/use_header.c", g_dir);
    snprintf(exe, sizeof exe, "%s/use_header", g_dir);
    write_file(src,
        "#include <stdio.h>\n#include \"cpg.h\"\n#include \"cpg_params.h\"\n"
        "#if CPG_PARAMS_DT_US != 10000\n#error dt\n#endif\n"
        "int main(void) {\n"
        "  const cpg_params_t p = CPG_PARAMS_DESIGNED;\n"
        "  const cpg_params_t q = CPG_PARAMS_PSO_OPTIMUM;\n"
        "  const float peak = cpg_free_pulse_peak(&p, CPG_PARAMS_DT_S, 500u);\n"
        "  printf(\"%.9g %.9g %.9g %.9g %.9g %d %d %.9g\\n\", (double)p.tu_s, (double)p.tv_s,\n"
        "         (double)p.s0, (double)p.b, (double)p.wfe, p.rectified ? 1 : 0,\n"
        "         peak == CPG_PARAMS_FREE_PULSE_PEAK && q.tu_s == p.tu_s, CPG_PARAMS_PSO_FITNESS);\n"
        "  return 0;\n}\n");
    snprintf(cmd, sizeof cmd, "%s -std=c99 -pedantic -Wall -Wextra -Werror -Wdouble-promotion "
             "-Wconversion -I%s -Ifirmware %s firmware/cpg.c -lm -o %s && %s", HT_CC, g_dir,
             src, exe, exe);
    st = run(cmd, out, sizeof out);
    if (st != 0) {
        print_error("%s\n%s\n", cmd, out);
        fail();
    }
    {
        double v[8];
        char *p = out;
        int i;
        for (i = 0; i < 8; i++) {
            v[i] = strtod(p, &p);
        }
        /* the header holds the float narrowing of the JSON's double optimum, exactly */
        assert_true((float)json_num(json, "Tu") == (float)v[0]);
        assert_true((float)json_num(json, "Tv") == (float)v[1]);
        assert_true((float)json_num(json, "s0") == (float)v[2]);
        assert_true((float)json_num(json, "b") == (float)v[3]);
        assert_true((float)json_num(json, "wfe") == (float)v[4]);
        assert_true(v[5] == 0.0);
        assert_true(v[6] == 1.0);
        assert_true(v[7] == json_num(json, "best"));
    }
    /* re-scoring the header's vector with cpg-fitness gives the recorded fitness */
    snprintf(cmd, sizeof cmd, "%s/cpg-fitness --json --params %.9g,%.9g,%.9g,%.9g,%.9g",
             HT_BIN, json_num(json, "Tu"), json_num(json, "Tv"), json_num(json, "s0"),
             json_num(json, "b"), json_num(json, "wfe"));
    assert_int_equal(run(cmd, out, sizeof out), 0);
    assert_true(json_num(out, "fitness") == json_num(json, "best"));
}

/* The default search reaches the goal (within 1e-4 of the best known pulse fitness,
 * docs/pso.md) on the seeds where a single global-best swarm of 64 x 500 stalled at
 * 0.3572-0.3574; it stops there (--target), and the header names its topology. The
 * 100-seed distribution is measured by make bench, not here. */
static void test_default_search_reaches_goal(void **state)
{
    static const int seeds[] = { 2, 6, 7 };
    char cmd[2048], json[8192], hdr[512], text[16384];
    size_t i;
    (void)state;
    snprintf(hdr, sizeof hdr, "%s/goal.h", g_dir);
    for (i = 0; i < sizeof seeds / sizeof seeds[0]; i++) {
        snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --json --seed %d --threads 2 "
                 "--target 0.36719 --out %s", HT_BIN, seeds[i], hdr);
        assert_int_equal(run(cmd, json, sizeof json), 0);
        if (!(json_num(json, "best") >= 0.36719)) {
            print_error("seed %d: best %.9g\n", seeds[i], json_num(json, "best"));
            fail();
        }
    }
    read_file(hdr, text, sizeof text);
    assert_non_null(strstr(text, "particles=128 iterations=200"));
    assert_non_null(strstr(text, "neighbours=1 restarts=6 target=0.36719"));
}

/* --goal stops the default search after the round that reaches the goal (issue 25: the
 * common case returns early), with the same result and counts on 1 and 2 threads;
 * --keep-going runs the whole search and records the same goal. */
static void test_goal_stops(void **state)
{
    char cmd[2048], j1[8192], j2[8192], jk[8192];
    (void)state;
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --json --seed 770003 --goal 0.36719 --threads 1", HT_BIN);
    assert_int_equal(run(cmd, j1, sizeof j1), 0);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --json --seed 770003 --goal 0.36719 --threads 2", HT_BIN);
    assert_int_equal(run(cmd, j2, sizeof j2), 0);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --json --seed 770003 --goal 0.36719 --keep-going "
             "--threads 2", HT_BIN);
    assert_int_equal(run(cmd, jk, sizeof jk), 0);
    assert_true(json_num(j1, "best") >= 0.36719);
    assert_true(json_num(j1, "evals") == json_num(j1, "goal_evals"));
    assert_true(json_num(j1, "evals") < 128.0 * 200.0 * 6.0);
    assert_true(json_num(j1, "best") == json_num(j2, "best"));
    assert_true(json_num(j1, "evals") == json_num(j2, "evals"));
    assert_true(json_num(j2, "evals_done") >= json_num(j2, "evals"));
    assert_true(json_num(jk, "evals") == 128.0 * 200.0 * 6.0);
    assert_true(json_num(jk, "goal_evals") == json_num(j1, "goal_evals"));
    assert_true(json_num(jk, "best") >= json_num(j1, "best"));
    expect_bad("cpg-pso --quiet --keep-going --out %H", "--keep-going is for --goal");
}

static void test_reproducible_header(void **state)
{
    char cmd[2048], a[16384], b[16384], h1[512], h2[512];
    (void)state;
    snprintf(h1, sizeof h1, "%s/h1.h", g_dir);
    snprintf(h2, sizeof h2, "%s/h2.h", g_dir);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --particles 20 --iterations 25 --seed 11 "
             "--threads 1 --out %s", HT_BIN, h1);
    assert_int_equal(run(cmd, NULL, 0), 0);
    snprintf(cmd, sizeof cmd, "%s/cpg-pso --quiet --particles 20 --iterations 25 --seed 11 "
             "--threads 2 --out %s", HT_BIN, h2);
    assert_int_equal(run(cmd, NULL, 0), 0);
    read_file(h1, a, sizeof a);
    read_file(h2, b, sizeof b);
    assert_string_equal(a, b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fitness_bad_input),
        cmocka_unit_test(test_pso_bad_input),
        cmocka_unit_test(test_negative_tau),
        cmocka_unit_test(test_unchanged_header_kept),
        cmocka_unit_test(test_interrupted_search),
        cmocka_unit_test(test_header_round_trip),
        cmocka_unit_test(test_reproducible_header),
        cmocka_unit_test(test_default_search_reaches_goal),
        cmocka_unit_test(test_goal_stops),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
