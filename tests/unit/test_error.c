/* test_error.c: the error list gives consistent names, messages and HTTP statuses. */
#include "lo_error.h"
#include "lo_test.h"

static void error_table_is_consistent(void)
{
    EXPECT_STR_EQ(lo_error_name(LO_EINVAL), "LO_EINVAL");
    EXPECT_INT_EQ(lo_error_http_status(LO_EINVAL), 422);
    EXPECT_INT_EQ(lo_error_http_status(LO_EBUSY), 429);
    EXPECT_INT_EQ(lo_error_http_status(12345), 500);
    EXPECT_STR_EQ(lo_error_name(12345), "LO_UNKNOWN");
}

static void error_set_fills_pointer_and_text(void)
{
    lo_error e;
    int rc = lo_error_set(&e, LO_EINVAL, "/grid/nodes", "must be at least %d", 3);
    EXPECT_INT_EQ(rc, LO_EINVAL);
    EXPECT_STR_EQ(e.pointer, "/grid/nodes");
    EXPECT_STR_EQ(e.text, "must be at least 3");
    EXPECT_INT_EQ(lo_error_set(NULL, LO_EIO, NULL, "x"), LO_EIO);
    lo_error_clear(&e);
    EXPECT_STR_EQ(e.pointer, "");
}

int main(void)
{
    TEST_RUN(error_table_is_consistent);
    TEST_RUN(error_set_fills_pointer_and_text);
    return TEST_DONE();
}
