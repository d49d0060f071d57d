/* test_cli.c: the programs' shared plumbing (tools/cli.c): the stop signals. */
#include "testutil.h"

#include <signal.h>

#include "cli.h"

/* SIGTERM and SIGINT stop with their number, SIGHUP only when asked for,
** SIGPIPE does not end the program. */
static void test_stop_signals(void **state)
{
    (void)state;
    signal(SIGHUP, SIG_IGN); /* as a program started under nohup */
    skc_cli_catch_stop(0);
    skc_cli_stop = 0;
    assert_int_equal(raise(SIGPIPE), 0);
    assert_int_equal(skc_cli_stop, 0);
    assert_int_equal(raise(SIGTERM), 0);
    assert_int_equal(skc_cli_stop, SIGTERM);
    assert_int_equal(raise(SIGINT), 0);
    assert_int_equal(skc_cli_stop, SIGINT);
    /* SIGHUP not caught: left as it was */
    struct sigaction hup;
    assert_int_equal(sigaction(SIGHUP, NULL, &hup), 0);
    assert_true(hup.sa_handler == SIG_IGN);
    skc_cli_stop = 0;
    assert_int_equal(raise(SIGHUP), 0);
    assert_int_equal(skc_cli_stop, 0);
    skc_cli_catch_stop(1);
    assert_int_equal(raise(SIGHUP), 0);
    assert_int_equal(skc_cli_stop, SIGHUP);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGHUP, SIG_DFL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stop_signals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
