/*
 * test_golden.c -- every byte of every output of the product pipelines
 * against the bytes the program wrote before (tests/golden/expected/): the
 * 'make run' and 'make durability' campaigns with their picks, headers, A2L
 * and closed loops, a sweep, a priority study, dp, ecms, patterns and
 * evaluate, the charge balance, verify and demand, each at a small budget,
 * together with every command's stdout, stderr and exit status.
 * tests/golden/golden.sh runs them and masks the provenance (elapsed times,
 * the version, the cycles' absolute directory; its header lists each mask);
 * 'diff -r' then has to find nothing.  A refactoring keeps the goldens as
 * they are; an intentional output change regenerates them with
 * 'make golden' (sh tests/golden/golden.sh build/pmopt tests/golden/expected)
 * in the commit that makes the change, whose message says why.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <stdio.h>

#include "test_util.h"

#define EXPECTED "tests/golden/expected"

static void outputs_equal_the_goldens(void **state)
{
    (void)state;
    char dir[1024], list[1200];
    assert_int_equal(scratch_dir_create(dir, sizeof dir, "golden"), 0);
    /* the goldens hold the whole set of files (a missing directory would
     * otherwise compare as "nothing to compare") */
    snprintf(list, sizeof list, "%s/expected.files", dir);
    assert_int_equal(sh("find " EXPECTED " -type f | wc -l > '%s'", list), 0);
    char count[64];
    read_into(list, count, sizeof count);
    assert_true(strtol(count, NULL, 10) > 100);

    char out[1100];
    snprintf(out, sizeof out, "%s/out", dir);
    assert_int_equal(sh("sh tests/golden/golden.sh '%s' '%s' > '%s/golden.log' 2>&1", pmopt(),
                        out, dir),
                     0);
    int rc = sh("diff -r " EXPECTED " '%s' > '%s/diff.txt'", out, dir);
    if (rc != 0) {
        printf("outputs differ from " EXPECTED " (first lines of diff -r):\n");
        sh("head -n 80 '%s/diff.txt'", dir);
        printf("(whole diff: %s/diff.txt; an intentional change: make golden)\n", dir);
    }
    assert_int_equal(rc, 0);
    printf("golden: %ld files equal to " EXPECTED "\n", strtol(count, NULL, 10));
    assert_int_equal(scratch_dir_remove(dir), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(outputs_equal_the_goldens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
