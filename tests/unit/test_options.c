/* test_options.c: a program's command line parsed by its table of options
** (tools/options.c): values and flags land where the table says, every form
** of a bad command line is refused, and the help shows each entry of the
** table, its text wrapped where the table says, in one column. */
#include "testutil.h"

#include "options.h"

static const char *port, *rate;
static int fast;

static const struct skc_opt table[] = {
    {"--port", 0, "PATH", "the port", &port, NULL},
    {"--rate", 0, "HZ", "frames per second\nsecond line", &rate, NULL},
    {"--fast", 0, NULL, "as fast as it goes", NULL, &fast},
    {"--a-very-long-option-name", 0, "X", "its text after two spaces", NULL, NULL},
    {NULL, 0, NULL, "a heading", NULL, NULL},
    {"--help", 'h', NULL, "this text", NULL, NULL},
};

static int run(const char **argv_in, int argc, const char **pos, int max_pos, int *n_pos)
{
    static char *argv[16];
    for (int k = 0; k < argc; k++)
        argv[k] = (char *)(uintptr_t)argv_in[k];
    port = rate = NULL;
    fast = 0;
    static char usage[1024];
    static const struct skc_opt_prog cmdline = {"prog", "help\n", NULL, "one INPUT only", usage,
                                                sizeof usage};
    return skc_opt_parse(&cmdline, table, SKC_OPT_N(table), argc, argv, pos, max_pos, n_pos);
}

static void test_values_flags_positionals(void **state)
{
    (void)state;
    const char *pos[2];
    int n = -1;
    const char *a[] = {"prog", "--port", "/dev/x", "in.csv", "--rate=120", "--fast", "-"};
    assert_int_equal(run(a, 7, pos, 2, &n), SKC_OPT_GO);
    assert_string_equal(port, "/dev/x");
    assert_string_equal(rate, "120");
    assert_int_equal(fast, 1);
    assert_int_equal(n, 2);
    assert_string_equal(pos[0], "in.csv");
    assert_string_equal(pos[1], "-"); /* stdin, not an option */
    /* a value that starts with '-' is still the option's value */
    const char *b[] = {"prog", "--rate", "-5"};
    assert_int_equal(run(b, 3, pos, 2, &n), SKC_OPT_GO);
    assert_string_equal(rate, "-5");
    assert_int_equal(n, 0);
    assert_null(port);
    assert_int_equal(fast, 0);
}

static void test_refused(void **state)
{
    (void)state;
    const char *pos[1];
    int n;
    const char *unknown[] = {"prog", "--prot", "x"};
    assert_int_equal(run(unknown, 3, pos, 1, &n), 2);
    const char *prefix[] = {"prog", "--po", "x"}; /* no abbreviations */
    assert_int_equal(run(prefix, 3, pos, 1, &n), 2);
    const char *longer[] = {"prog", "--portx", "x"};
    assert_int_equal(run(longer, 3, pos, 1, &n), 2);
    const char *missing[] = {"prog", "--port"};
    assert_int_equal(run(missing, 2, pos, 1, &n), 2);
    const char *flag_value[] = {"prog", "--fast=1"};
    assert_int_equal(run(flag_value, 2, pos, 1, &n), 2);
    const char *two[] = {"prog", "a", "b"};
    assert_int_equal(run(two, 3, pos, 1, &n), 2);
    const char *help[] = {"prog", "-h"};
    assert_int_equal(run(help, 2, pos, 1, &n), 0);
    const char *list[] = {"prog", "--list-options"};
    assert_int_equal(run(list, 2, pos, 1, &n), 0);
}

static void test_next_messages(void **state)
{
    (void)state;
    char err[128] = "";
    const struct skc_opt *hit;
    const char *v;
    char *argv[] = {(char *)"prog", (char *)"--fast=yes", (char *)"--bogus", (char *)"--port"};
    int i = 1;
    assert_int_equal(skc_opt_next(4, argv, &i, table, SKC_OPT_N(table), &hit, &v, err,
                                  sizeof err), -1);
    assert_string_equal(err, "--fast takes no value");
    i = 2;
    assert_int_equal(skc_opt_next(4, argv, &i, table, SKC_OPT_N(table), &hit, &v, err,
                                  sizeof err), -1);
    assert_string_equal(err, "unknown option --bogus");
    i = 3;
    assert_int_equal(skc_opt_next(4, argv, &i, table, SKC_OPT_N(table), &hit, &v, err,
                                  sizeof err), -1);
    assert_string_equal(err, "--port needs a value");
    assert_ptr_equal(skc_opt_find(table, SKC_OPT_N(table), "-h"), &table[5]);
    assert_ptr_equal(skc_opt_find(table, SKC_OPT_N(table), "--rate=3"), &table[1]);
    assert_null(skc_opt_find(table, SKC_OPT_N(table), "-x"));
}

static void test_help_text(void **state)
{
    (void)state;
    char buf[1024];
    skc_opt_help_text(buf, sizeof buf, "HEAD\n", table, SKC_OPT_N(table), "TAIL\n");
    /* the column: two spaces after the widest label that fits ("-h, --help"
    ** and "--port PATH" are 10 and 11 wide: 2 + 11 + 2 = 15) */
    const char *want = "HEAD\n"
                       "  --port PATH  the port\n"
                       "  --rate HZ    frames per second\n"
                       "               second line\n"
                       "  --fast       as fast as it goes\n"
                       "  --a-very-long-option-name X  its text after two spaces\n"
                       "a heading\n"
                       "  -h, --help   this text\n"
                       "TAIL\n";
    assert_string_equal(buf, want);
    /* cut to the buffer, still a string */
    char small[8];
    skc_opt_help_text(small, sizeof small, "HEAD\n", table, SKC_OPT_N(table), NULL);
    assert_string_equal(small, "HEAD\n  ");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_values_flags_positionals),
        cmocka_unit_test(test_refused),
        cmocka_unit_test(test_next_messages),
        cmocka_unit_test(test_help_text),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
