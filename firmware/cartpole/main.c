/* pendsim's cart-pole firmware for the Arduino Mega 2560 (ATmega2560, 16 MHz), plain avr-libc.
 *
 * - The two quadrature encoders are decoded in external interrupts, both edges of both
 *   channels (INT0/INT1: the cart; INT4/INT5: the pendulum), a 16-entry table per edge; an
 *   edge that skips a state (both channels changed) is counted in encoder_errors.
 * - Timer2 (clk/128, CTC) interrupts every PERIOD_CYCLES: the counts are taken there, at the
 *   sample instant, and the main loop runs the sample: the safety checks, the law (the
 *   exported fixed-point step, law.h/law.c from `pendsim firmware`), the motor's PWM and
 *   direction, then the sample's line queued for the UART (with the input as the PWM
 *   applies it: 800 levels of 15 mV).
 * - The UART sends from a ring by its data-register-empty interrupt, so the next sample never
 *   waits for the wire. A line that does not fit the ring is not sent (dropped_lines); its
 *   sequence number is then missing from the log, which `pendsim record` reports.
 * - The line (docs/identification.md): seq,time_us,cart_count,pendulum_count,u_q*xx\n, with
 *   the counts from the rig's zero and u_q the input applied from that sample on (±32 767 is
 *   ±12 V). Lines starting with '#' are the firmware's messages (armed, stopped, why).
 *
 * Built as `pendsim firmware cartpole --design D` builds it:
 *   avr-gcc -mmcu=atmega2560 -DF_CPU=16000000UL -Os -std=gnu99 -I. -IBUILD main.c BUILD/law.c
 * where BUILD holds build.h (the mode and the law's names) and the exported law. */
#include <stdint.h>

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "build.h"
#include "rig.h"

#define BIT(b) (1u << (b))
#define INVALID 2
#define TX 256u /* the UART's ring: uint8_t indices wrap by themselves */
#define LINE 64u

enum { CART = 0, PENDULUM = 1 };
enum { WAITING = 0, BALANCING = 1, EXCITING = 2, STOPPED = 3 };
enum { NO_STOP = 0, RAIL_END = 1, PENDULUM_LOST = 2 };

/* the count's change from state (A << 1 | B) before to after: index before << 2 | after */
static const int8_t STEP[16] = {0, -1, 1, INVALID, 1, 0, INVALID, -1,
                                -1, INVALID, 0, 1, INVALID, 1, -1, 0};

static volatile int32_t count[2] = {0, PENDULUM_BOOT_COUNT};
static volatile uint8_t phase[2];
static volatile int32_t sampled[2];
static volatile uint32_t ticks;
static volatile uint8_t pending;
static volatile uint8_t tx[TX];
static volatile uint8_t tx_head, tx_tail;

/* Diagnostics, kept from power-up; printed when the motor stops, read by pendsim's harness. */
volatile uint16_t worst_latency; /* cycles from a sample's instant to its PWM written */
volatile uint16_t worst_loop;    /* cycles from a sample's instant to its line queued */
volatile uint16_t overruns;      /* samples that came before the last one was done */
volatile uint16_t encoder_errors;
volatile uint16_t dropped_lines;
volatile uint8_t mode = WAITING;
volatile uint8_t stop_reason = NO_STOP;

#ifdef LAW_STATE
static LAW_STATE law;
#endif

static uint8_t channels(uint8_t pins, uint8_t a, uint8_t b)
{
    return (uint8_t)((((pins >> a) & 1u) << 1) | ((pins >> b) & 1u));
}

static inline __attribute__((always_inline)) void decode(uint8_t i, uint8_t now)
{
    int8_t d = STEP[(uint8_t)(phase[i] << 2) | now];
    phase[i] = now;
    if (d == INVALID) {
        ++encoder_errors;
    } else {
        count[i] += d;
    }
}

ISR(INT0_vect)
{
    decode(CART, channels(CART_ENCODER_INPUT, CART_A_BIT, CART_B_BIT));
}
ISR(INT1_vect, ISR_ALIASOF(INT0_vect));

ISR(INT4_vect)
{
    decode(PENDULUM, channels(PENDULUM_ENCODER_INPUT, PENDULUM_A_BIT, PENDULUM_B_BIT));
}
ISR(INT5_vect, ISR_ALIASOF(INT4_vect));

ISR(TIMER2_COMPA_vect)
{
    SAMPLE_PORT ^= BIT(SAMPLE_BIT);
    sampled[CART] = count[CART];
    sampled[PENDULUM] = count[PENDULUM];
    ++ticks;
    if (pending) {
        ++overruns;
    }
    pending = 1;
}

ISR(USART0_UDRE_vect)
{
    UDR0 = tx[tx_tail];
    ++tx_tail;
    if (tx_tail == tx_head) {
        UCSR0B &= (uint8_t)~BIT(UDRIE0);
    }
}

/* n bytes into the UART's ring, or nothing (and a dropped line) if they do not fit */
static void send(const char *text, uint8_t n)
{
    uint8_t i, head = tx_head;
    if ((uint8_t)(tx_tail - head - 1u) < n) {
        ++dropped_lines;
        return;
    }
    for (i = 0; i < n; ++i) {
        tx[head++] = (uint8_t)text[i];
    }
    cli();
    tx_head = head;
    UCSR0B |= BIT(UDRIE0);
    sei();
}

/* decimal digits by subtracting powers of ten: a few hundred cycles for the numbers of a
 * line, where avr-libc's ltoa divides (about 1 800 cycles each) */
static char *decimal(char *p, uint32_t v)
{
    static const uint32_t TEN[9] = {1000000000ul, 100000000ul, 10000000ul, 1000000ul, 100000ul,
                                    10000ul, 1000ul, 100ul, 10ul};
    uint8_t i, started = 0;
    for (i = 0; i < 9; ++i) {
        char digit = '0';
        while (v >= TEN[i]) {
            v -= TEN[i];
            ++digit;
        }
        if (digit != '0' || started) {
            *p++ = digit;
            started = 1;
        }
    }
    *p++ = (char)('0' + v);
    return p;
}

static char *number(char *p, int32_t value)
{
    if (value < 0) {
        *p++ = '-';
        return decimal(p, (uint32_t)-value);
    }
    return decimal(p, (uint32_t)value);
}

static char *text(char *p, const char *s)
{
    while (*s) {
        *p++ = *s++;
    }
    return p;
}

/* A message for the log, sent after the sample's input is out (so that writing it never
 * delays the motor): set by the sample's control, sent by the main loop. */
static const char *note;

static void message(const char *what)
{
    char line[128];
    char *p = text(line, "# ");
    p = text(p, what);
    if (mode == STOPPED) {
        p = text(p, "; worst latency ");
        p = number(p, worst_latency);
        p = text(p, " cycles, worst loop ");
        p = number(p, worst_loop);
        p = text(p, " cycles, overruns ");
        p = number(p, overruns);
        p = text(p, ", encoder errors ");
        p = number(p, encoder_errors);
    }
    *p++ = '\n';
    send(line, (uint8_t)(p - line));
}

/* the sample's line: seq,time_us,cart,pendulum,u_q*xx\n */
static void stream(uint32_t k, const int32_t c[2], int16_t u)
{
    static const char HEX[] = "0123456789abcdef";
    char line[LINE];
    char *p = number(line, (int32_t)(k & 0xffffu));
    uint8_t sum = 0;
    const char *q;
    *p++ = ',';
    p = decimal(p, k * PERIOD_US);
    *p++ = ',';
    p = number(p, c[CART]);
    *p++ = ',';
    p = number(p, c[PENDULUM]);
    *p++ = ',';
    p = number(p, u);
    for (q = line; q < p; ++q) {
        sum ^= (uint8_t)*q;
    }
    *p++ = '*';
    *p++ = HEX[sum >> 4];
    *p++ = HEX[sum & 15u];
    *p++ = '\n';
    send(line, (uint8_t)(p - line));
}

/* The motor driver. The PWM's high time of PWM_TOP + 1 cycles is |u_q| × 800 / 32 768,
 * rounded (× 25 / 1024); in fast PWM the pin is high for OCR1A + 1 cycles, and OCR1A is
 * double-buffered, taking effect at the next PWM period. The direction, and the pin held low
 * or high with the timer disconnected (no time, all the time), change then too: in Timer1's
 * overflow interrupt, once. So a new input reaches the motor whole, at a PWM period's start.
 * What the log records is applied(): the high time as a u_q (× 32 767 / 800). */
static volatile uint8_t next_output; /* bit 0: direction (+), bit 1: connected, bit 2: held high */

ISR(TIMER1_OVF_vect)
{
    uint8_t output = next_output;
    if (output & 1u) {
        MOTOR_DIR_PORT |= BIT(MOTOR_DIR_BIT);
    } else {
        MOTOR_DIR_PORT &= (uint8_t)~BIT(MOTOR_DIR_BIT);
    }
    if (output & 2u) {
        TCCR1A |= BIT(COM1A1);
    } else { /* disconnected first: simavr drives the pin from PORT only once it is */
        TCCR1A &= (uint8_t)~BIT(COM1A1);
        if (output & 4u) {
            MOTOR_PWM_PORT |= BIT(MOTOR_PWM_BIT);
        } else {
            MOTOR_PWM_PORT &= (uint8_t)~BIT(MOTOR_PWM_BIT);
        }
    }
    TIMSK1 = 0;
}

static uint16_t high_time(int16_t u)
{
    uint16_t magnitude = (uint16_t)(u < 0 ? -(int32_t)u : u);
    return (uint16_t)(((uint32_t)magnitude * 25u + 512u) >> 10);
}

static void motor(int16_t u)
{
    uint16_t high = high_time(u);
    uint8_t output = u < 0 ? 0u : 1u;
    if (high == 0 || high > PWM_TOP) {
        output |= high ? 4u : 0u;
    } else {
        output |= 2u;
    }
    cli();
    if (output & 2u) {
        OCR1A = high - 1u;
    }
    next_output = output;
    TIFR1 = BIT(TOV1);
    TIMSK1 = BIT(TOIE1);
    sei();
}

/* the input as the PWM applies it: its high time as a u_q */
static int16_t applied(int16_t u)
{
    int16_t q = (int16_t)(((uint32_t)high_time(u) * 32767u + 400u) / 800u);
    return u < 0 ? (int16_t)-q : q;
}

static int32_t magnitude(int32_t v)
{
    return v < 0 ? -v : v;
}

/* the pendulum's count within half a revolution of upright */
static int32_t wrapped(int32_t c)
{
    while (c >= PENDULUM_COUNTS_PER_REV / 2) {
        c -= PENDULUM_COUNTS_PER_REV;
    }
    while (c < -PENDULUM_COUNTS_PER_REV / 2) {
        c += PENDULUM_COUNTS_PER_REV;
    }
    return c;
}

static void stop(uint8_t why, const char *what)
{
    motor(0);
    mode = STOPPED;
    stop_reason = why;
    note = what;
}

/* one sample's input, u_q, from the counts taken at its instant */
static int16_t control(const int32_t c[2], uint32_t k)
{
    int32_t theta = wrapped(c[PENDULUM]);
    if (mode == STOPPED) {
        return 0;
    }
    if (magnitude(c[CART]) > RAIL_STOP_COUNTS) {
        stop(RAIL_END, "stop: rail end");
        return 0;
    }
#ifdef MODE_EXCITE
    {
        static uint16_t lfsr = 0xACE1u;
        static uint8_t held = EXCITE_HOLD;
        static int32_t level;
        (void)theta;
        if (k <= SETTLE_SAMPLES || k > SETTLE_SAMPLES + EXCITE_SAMPLES) {
            if (mode == EXCITING) {
                mode = WAITING;
                note = "excitation: end";
            }
            return 0;
        }
        if (mode == WAITING) {
            mode = EXCITING;
            note = "excitation: start";
        }
        if (++held >= EXCITE_HOLD) {
            held = 0;
            /* x^16 + x^14 + x^13 + x^11 + 1, one step per level */
            uint16_t bit = (uint16_t)(((lfsr >> 0) ^ (lfsr >> 2) ^ (lfsr >> 3) ^ (lfsr >> 5)) & 1u);
            lfsr = (uint16_t)((lfsr >> 1) | (bit << 15));
            level = (lfsr & 1u) ? EXCITE_LEVEL : -EXCITE_LEVEL;
        }
        {
            int32_t u = level - EXCITE_CART_GAIN * c[CART];
            return (int16_t)(u > 32767 ? 32767 : (u < -32767 ? -32767 : u));
        }
    }
#else
    {
        static uint16_t inside;
        (void)k;
        if (mode == WAITING) {
            if (magnitude(theta) <= ARM_COUNTS && magnitude(c[CART]) <= ARM_CART_COUNTS) {
                ++inside;
            } else {
                inside = 0;
            }
            if (inside < ARM_SAMPLES) {
                return 0;
            }
            LAW_INIT(&law);
            mode = BALANCING;
            note = "armed";
        }
        if (magnitude(theta) > LOST_COUNTS) {
            stop(PENDULUM_LOST, "stop: pendulum lost");
            return 0;
        }
        {
            const int32_t y[2] = {c[CART], theta};
            return LAW_STEP(&law, y, 0);
        }
    }
#endif
}

int main(void)
{
    MOTOR_PWM_DDR |= BIT(MOTOR_PWM_BIT);
    MOTOR_DIR_DDR |= BIT(MOTOR_DIR_BIT);
    SAMPLE_DDR |= BIT(SAMPLE_BIT);
    /* Timer1: fast PWM, TOP = ICR1 (mode 14), clk/1, OC1A connected when the duty is neither
     * 0 nor full. The mode and TOP before the clock: simavr sets the timer up when it starts. */
    TCCR1A = BIT(WGM11);
    TCCR1B = BIT(WGM13) | BIT(WGM12);
    ICR1 = PWM_TOP;
    TCCR1B = BIT(WGM13) | BIT(WGM12) | BIT(CS10);
    /* UART0: 1 Mbaud 8N1, transmit only */
    UCSR0A = BIT(U2X0);
    UBRR0 = UART_UBRR;
    UCSR0B = BIT(TXEN0);
    UCSR0C = BIT(UCSZ01) | BIT(UCSZ00);
    /* encoders: any change on INT0, INT1, INT4, INT5 */
    phase[CART] = channels(CART_ENCODER_INPUT, CART_A_BIT, CART_B_BIT);
    phase[PENDULUM] = channels(PENDULUM_ENCODER_INPUT, PENDULUM_A_BIT, PENDULUM_B_BIT);
    EICRA = BIT(ISC00) | BIT(ISC10);
    EICRB = BIT(ISC40) | BIT(ISC50);
    EIFR = BIT(INTF0) | BIT(INTF1) | BIT(INTF4) | BIT(INTF5);
    EIMSK = BIT(INT0) | BIT(INT1) | BIT(INT4) | BIT(INT5);
    /* The sample: Timer2 (CTC, clk/128, 125 counts = PERIOD_CYCLES), whose interrupt comes
     * after the encoders' and before the UART's and Timer1's. Timer4 (CTC, clk/1, the same
     * period) runs in step with it, without an interrupt: TCNT4 is the cycles since the
     * sample's instant. TSM holds both prescalers until both are set up (simavr starts each
     * at its TCNT write, two instructions apart). */
    GTCCR = BIT(TSM) | BIT(PSRASY) | BIT(PSRSYNC);
    TCCR2A = BIT(WGM21);
    TCCR2B = BIT(CS22) | BIT(CS20);
    OCR2A = (uint8_t)(PERIOD_CYCLES / 128u - 1u);
    TCCR4A = 0;
    TCCR4B = BIT(WGM42) | BIT(CS40);
    OCR4A = PERIOD_CYCLES - 1u;
    TCNT2 = 0;
    TCNT4 = 0;
    TIFR2 = BIT(OCF2A);
    TIMSK2 = BIT(OCIE2A);
    GTCCR = 0;
    set_sleep_mode(SLEEP_MODE_IDLE);
    sei();
    message("pendsim cartpole firmware: " BUILD_NAME);
    for (;;) {
        int32_t c[2];
        uint32_t k;
        uint16_t cycles;
        int16_t u;
        cli();
        while (!pending) {
            sleep_enable();
            sei();
            sleep_cpu();
            sleep_disable();
            cli();
        }
        pending = 0;
        c[CART] = sampled[CART];
        c[PENDULUM] = sampled[PENDULUM];
        k = ticks;
        sei();
        u = control(c, k);
        motor(u);
        cycles = TCNT4;
        if (cycles > worst_latency) {
            worst_latency = cycles;
        }
        u = applied(u);
        if (note) {
            message(note);
            note = 0;
        }
        stream(k, c, u);
        cycles = TCNT4;
        if (cycles > worst_loop) {
            worst_loop = cycles;
        }
    }
}
