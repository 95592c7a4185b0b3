/*
 * test_canopen402.c - the CiA 402 state machine (firmware/canopen/co402.c)
 * against an oracle written from the transition table of CiA 402-2 (figure
 * "state machine", table "command coding"): every state x every
 * controlword value of bits 0-3 and 7, both fault-reset histories.
 */
#include <string.h>
#include "test_support.h"
#include "co402.h"

/* the statusword masks of CiA 402 (as canopen's BaseNode402 uses them) */
static const struct {
    co402_state_t s;
    uint16_t mask, value;
} sw_masks[] = {
    {CO402_NOT_READY, 0x4F, 0x00},          {CO402_SWITCH_ON_DISABLED, 0x4F, 0x40},
    {CO402_READY_TO_SWITCH_ON, 0x6F, 0x21}, {CO402_SWITCHED_ON, 0x6F, 0x23},
    {CO402_OPERATION_ENABLED, 0x6F, 0x27},  {CO402_QUICK_STOP_ACTIVE, 0x6F, 0x07},
    {CO402_FAULT_REACTION_ACTIVE, 0x4F, 0x0F}, {CO402_FAULT, 0x4F, 0x08},
};

/* The oracle: the next state for (state, controlword, reset edge), and
 * whether the power stage is switched. */
static co402_state_t oracle(co402_state_t s, uint16_t cw, int edge, co402_do_t *act)
{
    int dv = (cw & 0x02) == 0;                          /* disable voltage 0xxx xx0x */
    int qs = !dv && (cw & 0x04) == 0;                   /* quick stop 0xxx x01x      */
    int sd = !dv && !qs && (cw & 0x01) == 0;            /* shutdown 0xxx x110        */
    int so = !dv && !qs && (cw & 0x0F) == 0x07;         /* switch on 0xxx 0111       */
    int en = (cw & 0x0F) == 0x0F;                       /* enable operation 1111     */
    *act = CO402_DO_NOTHING;
    switch (s) {
    case CO402_FAULT:
        if (edge) {
            *act = CO402_DO_FAULT_RESET;
            return CO402_SWITCH_ON_DISABLED;               /* 15 */
        }
        return s;
    case CO402_SWITCH_ON_DISABLED:
        return (sd && (cw & 0x80) == 0) ? CO402_READY_TO_SWITCH_ON : s; /* 2 */
    case CO402_READY_TO_SWITCH_ON:
        if (dv || qs) return CO402_SWITCH_ON_DISABLED;     /* 7 */
        if (so) return CO402_SWITCHED_ON;                  /* 3 */
        if (en) { *act = CO402_DO_ENABLE; return CO402_OPERATION_ENABLED; } /* 3+4 */
        return s;
    case CO402_SWITCHED_ON:
        if (dv || qs) return CO402_SWITCH_ON_DISABLED;     /* 10 */
        if (sd) return CO402_READY_TO_SWITCH_ON;           /* 6 */
        if (en) { *act = CO402_DO_ENABLE; return CO402_OPERATION_ENABLED; } /* 4 */
        return s;
    case CO402_OPERATION_ENABLED:
        if (en) return s;
        *act = CO402_DO_DISABLE;
        if (dv) return CO402_SWITCH_ON_DISABLED;           /* 9 */
        if (qs) return CO402_QUICK_STOP_ACTIVE;            /* 11 */
        if (sd) return CO402_READY_TO_SWITCH_ON;           /* 8 */
        return CO402_SWITCHED_ON;                          /* 5 */
    case CO402_QUICK_STOP_ACTIVE:
        return dv ? CO402_SWITCH_ON_DISABLED : s;          /* 12; 16 not with option 0 */
    default:
        return s;                                          /* NOT READY, FAULT REACTION */
    }
}

static void test_every_state_and_command(void **state)
{
    int st, cw, prev, checked = 0;
    (void)state;
    for (st = CO402_NOT_READY; st <= CO402_FAULT; st++) {
        for (prev = 0; prev < 2; prev++) {
            for (cw = 0; cw < 0x100; cw++) {
                co402_t m;
                co402_do_t want_act, got_act;
                co402_state_t want;
                uint16_t c = (uint16_t)(cw | 0x0300); /* halt and bit 9 are not commands */
                co402_init(&m);
                m.state = (co402_state_t)st;
                m.last_cw = prev ? 0x0080 : 0x0000;
                want = oracle((co402_state_t)st, c, (c & 0x80) != 0 && !prev, &want_act);
                got_act = co402_controlword(&m, c);
                if (m.state != want || got_act != want_act) {
                    fail_msg("%s + controlword 0x%04X (previous bit 7 %d): %s / action %d, expected %s / %d",
                             co402_name((co402_state_t)st), c, prev, co402_name(m.state), got_act, co402_name(want),
                             want_act);
                }
                checked++;
            }
        }
    }
    assert_int_equal(checked, 8 * 2 * 256);
}

static void test_statusword_of_every_state(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < sizeof sw_masks / sizeof sw_masks[0]; i++) {
        co402_t m;
        size_t j;
        co402_init(&m);
        m.state = sw_masks[i].s;
        assert_int_equal(co402_statusword(&m) & sw_masks[i].mask, sw_masks[i].value);
        for (j = 0; j < sizeof sw_masks / sizeof sw_masks[0]; j++) { /* and no other state's */
            if (j != i) {
                assert_false((co402_statusword(&m) & sw_masks[j].mask) == sw_masks[j].value &&
                             sw_masks[j].mask >= sw_masks[i].mask);
            }
        }
    }
}

/* The path canopen's BaseNode402 takes to OPERATION ENABLED, a fault, the
 * reset: the reset needs a rising edge, a held bit 7 resets once. */
static void test_master_path_fault_and_reset(void **state)
{
    co402_t m;
    (void)state;
    co402_init(&m);
    assert_int_equal(co402_controlword(&m, 0x06), CO402_DO_NOTHING);
    assert_int_equal(m.state, CO402_NOT_READY); /* no command before initialisation */
    co402_ready(&m);
    assert_int_equal(m.state, CO402_SWITCH_ON_DISABLED);
    assert_int_equal(co402_controlword(&m, 0x06), CO402_DO_NOTHING);
    assert_int_equal(co402_controlword(&m, 0x07), CO402_DO_NOTHING);
    assert_int_equal(co402_controlword(&m, 0x0F), CO402_DO_ENABLE);
    assert_true(co402_enabled(&m));
    assert_int_equal(co402_fault(&m), 1);
    assert_int_equal(m.state, CO402_FAULT_REACTION_ACTIVE);
    assert_int_equal(co402_controlword(&m, 0x80), CO402_DO_NOTHING); /* not during the reaction */
    co402_period(&m);
    assert_int_equal(m.state, CO402_FAULT);
    assert_int_equal(co402_controlword(&m, 0x80), CO402_DO_NOTHING); /* bit 7 was already 1 */
    assert_int_equal(co402_controlword(&m, 0x00), CO402_DO_NOTHING);
    assert_int_equal(co402_controlword(&m, 0x80), CO402_DO_FAULT_RESET);
    co402_reset_failed(&m);
    assert_int_equal(m.state, CO402_FAULT);
    assert_int_equal(co402_controlword(&m, 0x80), CO402_DO_NOTHING); /* held: no second edge */
    assert_int_equal(co402_controlword(&m, 0x00), CO402_DO_NOTHING);
    assert_int_equal(co402_controlword(&m, 0x80), CO402_DO_FAULT_RESET);
    assert_int_equal(m.state, CO402_SWITCH_ON_DISABLED);
    assert_int_equal(co402_controlword(&m, 0x86), CO402_DO_NOTHING); /* shutdown with bit 7 held */
    assert_int_equal(m.state, CO402_SWITCH_ON_DISABLED);
    assert_int_equal(co402_controlword(&m, 0x06), CO402_DO_NOTHING);
    assert_int_equal(m.state, CO402_READY_TO_SWITCH_ON);
    /* a fault where the outputs are off needs no reaction from the caller */
    assert_int_equal(co402_fault(&m), 0);
}

static void test_quick_stop_and_failed_enable(void **state)
{
    co402_t m;
    (void)state;
    co402_init(&m);
    co402_ready(&m);
    (void)co402_controlword(&m, 0x06);
    assert_int_equal(co402_controlword(&m, 0x0F), CO402_DO_ENABLE); /* 3 + 4 at once */
    co402_enable_failed(&m);
    assert_int_equal(m.state, CO402_SWITCHED_ON);
    assert_int_equal(co402_controlword(&m, 0x0F), CO402_DO_ENABLE);
    assert_int_equal(co402_controlword(&m, 0x0B), CO402_DO_DISABLE); /* quick stop */
    assert_int_equal(m.state, CO402_QUICK_STOP_ACTIVE);
    assert_int_equal(co402_controlword(&m, 0x0F), CO402_DO_NOTHING); /* no 16 with option 0 */
    co402_period(&m);
    assert_int_equal(m.state, CO402_SWITCH_ON_DISABLED); /* 12 */
    /* the drive's own reactions */
    (void)co402_controlword(&m, 0x06);
    (void)co402_controlword(&m, 0x0F);
    co402_quick_stop(&m);
    assert_int_equal(m.state, CO402_QUICK_STOP_ACTIVE);
    co402_disable_voltage(&m);
    assert_int_equal(m.state, CO402_SWITCH_ON_DISABLED);
    assert_string_equal(co402_name(CO402_FAULT), "FAULT");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_state_and_command),
        cmocka_unit_test(test_statusword_of_every_state),
        cmocka_unit_test(test_master_path_fault_and_reset),
        cmocka_unit_test(test_quick_stop_and_failed_enable),
    };
    return cmocka_run_group_tests_name("cia402", tests, NULL, NULL);
}
