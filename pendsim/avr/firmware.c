/* pendsim's processor-in-the-loop firmware for an ATmega2560 or ATmega328P at 16 MHz.
 *
 * It runs one exported law once per frame received on UART0, 1 Mbaud 8N1 (U2X, UBRR0 = 1).
 * "glue.h", written by pendsim for the law, names its header, state, init and the call
 * law_call(state, frame) that unpacks a frame into the step's arguments.
 *   in:  0xA5, then the step's arguments as their C types, little-endian (LAW_IN_BYTES)
 *   out: 0x5A, the returned input (sizeof(LAW_OUT_TYPE) bytes), then the step's cycles (uint32)
 * The byte 0xE5 in place of 0xA5 ends the run (the firmware sleeps with interrupts off, and
 * simavr stops).
 * Timer1 runs at clk/1 and counts the CPU cycles of the step exactly, modulo 65 536; Timer2 at
 * clk/1024 counts how many times that wrapped (a step of up to 262 143 cycles is measured);
 * the cost of reading Timer1 is measured once and taken off.
 * The received bytes are buffered by the UART's interrupt; the CPU sleeps (idle) between
 * frames. Generated around the law by pendsim.avr. */
#include <stdint.h>
#include <string.h>

#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include "glue.h"

#ifndef USART0_RX_vect /* the ATmega328P has one USART */
#define USART0_RX_vect USART_RX_vect
#endif

#define RING 64u

static volatile uint8_t ring[RING];
static volatile uint8_t head, tail;

ISR(USART0_RX_vect)
{
    uint8_t next = (uint8_t)((head + 1u) % RING);
    uint8_t byte = UDR0;
    if (next != tail) {
        ring[head] = byte;
        head = next;
    }
}

static uint8_t take(void)
{
    uint8_t byte;
    cli();
    while (head == tail) {
        sleep_enable();
        sei();
        sleep_cpu();
        sleep_disable();
        cli();
    }
    byte = ring[tail];
    tail = (uint8_t)((tail + 1u) % RING);
    sei();
    return byte;
}

static void put(uint8_t byte)
{
    while (!(UCSR0A & (1 << UDRE0))) {
    }
    UDR0 = byte;
}

static void put_bytes(const void *data, uint8_t n)
{
    const uint8_t *p = (const uint8_t *)data;
    uint8_t i;
    for (i = 0; i < n; ++i) {
        put(p[i]);
    }
}

/* Cycles between two readings of Timer1 (t0, t1: exact modulo 65 536) given two readings of
 * Timer2 around them (c0 before t0, c1 after t1: 1024 cycles a count, so the interval is known
 * to within 2048 cycles, which settles the number of wraps). */
static uint32_t elapsed(uint16_t t0, uint16_t t1, uint8_t c0, uint8_t c1)
{
    uint16_t fine = (uint16_t)(t1 - t0);
    int32_t coarse = (int32_t)(uint8_t)(c1 - c0) * 1024l;
    int32_t wraps = (coarse - (int32_t)fine + 32768l) >> 16;
    return (uint32_t)fine + (wraps > 0 ? (uint32_t)wraps << 16 : 0ul);
}

int main(void)
{
    static LAW_STATE state;
    uint8_t frame[LAW_IN_BYTES];
    uint16_t t0, t1, overhead;
    uint8_t i, c0, c1;
    uint32_t cycles;
    LAW_OUT_TYPE u;

    UCSR0A = (1 << U2X0);
    UBRR0 = 1;
    UCSR0B = (1 << RXEN0) | (1 << TXEN0) | (1 << RXCIE0);
    UCSR0C = (1 << UCSZ01) | (1 << UCSZ00);
    TCCR1A = 0;
    TCCR1B = (1 << CS10);
    TCCR2A = 0;
    TCCR2B = (1 << CS22) | (1 << CS21) | (1 << CS20);
    set_sleep_mode(SLEEP_MODE_IDLE);
    t0 = TCNT1;
    t1 = TCNT1;
    overhead = (uint16_t)(t1 - t0);
    law_init(&state);
    sei();
    for (;;) {
        uint8_t sync = take();
        if (sync == 0xE5) {
            break;
        }
        if (sync != 0xA5) {
            continue;
        }
        for (i = 0; i < LAW_IN_BYTES; ++i) {
            frame[i] = take();
        }
        law_unpack(frame);
        c0 = TCNT2;
        t0 = TCNT1;
        u = law_step(&state);
        t1 = TCNT1;
        c1 = TCNT2;
        cycles = elapsed(t0, t1, c0, c1) - overhead;
        put(0x5A);
        put_bytes(&u, sizeof u);
        put_bytes(&cycles, sizeof cycles);
    }
    while (!(UCSR0A & (1 << TXC0))) {
    }
    cli();
    sleep_enable();
    sleep_cpu();
    return 0;
}
