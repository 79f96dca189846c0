/* pendsim's simavr harness: one AVR firmware, its UART0 driven from stdin, every byte it
 * sends reported with the CPU cycle at which it was written to UDR0.
 *
 *   pendsim-simavr MCU FREQUENCY FIRMWARE.elf
 *
 * Commands on stdin, one per line:
 *   send HEX      queue these bytes for the firmware's UART0 receiver (the AVR takes them at
 *                 its baud rate: simavr times each received byte)
 *   run CYCLE     run the AVR until its cycle counter reaches CYCLE (or it stops); then print
 *                 "o CYCLE BYTE" for each byte it wrote to UDR0 meanwhile, and "t CYCLE STATE"
 *   wait N CYCLE  the same, stopping as soon as N bytes have been written since the command
 *   quit
 * STATE is "running", "done" (the firmware slept with interrupts off) or "crashed".
 * Built by pendsim (cc, libsimavr); see pendsim/avr/__init__.py. */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_cycle_timers.h"
#include "sim_elf.h"
#include "sim_irq.h"

#define QUEUE 4096

static avr_t *avr;
static avr_irq_t *to_avr;
static unsigned long written;
static uint8_t queue[QUEUE];
static size_t queued, taken;
static int xoff;

static void feed(void)
{
    while (!xoff && taken < queued) {
        avr_raise_irq(to_avr, queue[taken++]);
    }
    if (taken == queued) {
        taken = queued = 0;
    }
}

static void on_output(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    printf("o %llu %u\n", (unsigned long long)avr->cycle, (unsigned)(value & 0xff));
    ++written;
}

static void on_xon(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    (void)param;
    xoff = 0;
    feed();
}

static void on_xoff(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    (void)param;
    xoff = 1;
}

static void to_stderr(struct avr_t *avr_, const int level, const char *format, va_list ap)
{
    (void)avr_;
    if (level <= LOG_WARNING) { /* simavr's messages stay off the protocol on stdout */
        vfprintf(stderr, format, ap);
    }
}

/* A timer at the cycle a run ends, so that a sleeping CPU (which simavr advances from one
 * timer to the next) stops there exactly rather than at the next event of its own. */
static avr_cycle_count_t stop_here(struct avr_t *avr_, avr_cycle_count_t when, void *param)
{
    (void)avr_;
    (void)when;
    (void)param;
    return 0;
}

static const char *state_name(int state)
{
    if (state == cpu_Done) {
        return "done";
    }
    return state == cpu_Crashed ? "crashed" : "running";
}

static int hex_value(char c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    return -1;
}

int main(int argc, char **argv)
{
    elf_firmware_t firmware;
    uint32_t flags = 0;
    char line[2 * QUEUE + 16];
    int state = cpu_Running;
    if (argc != 4) {
        fprintf(stderr, "usage: %s MCU FREQUENCY FIRMWARE.elf\n", argv[0]);
        return 2;
    }
    avr_global_logger_set(to_stderr);
    memset(&firmware, 0, sizeof firmware);
    if (elf_read_firmware(argv[3], &firmware) != 0) {
        fprintf(stderr, "cannot read firmware %s\n", argv[3]);
        return 2;
    }
    avr = avr_make_mcu_by_name(argv[1]);
    if (avr == NULL) {
        fprintf(stderr, "simavr does not know the MCU %s\n", argv[1]);
        return 2;
    }
    avr_init(avr);
    avr->log = 0;
    firmware.frequency = (uint32_t)strtoul(argv[2], NULL, 10);
    avr_load_firmware(avr, &firmware);
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    to_avr = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(
        avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_output, NULL);
    avr_irq_register_notify(
        avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, NULL);
    avr_irq_register_notify(
        avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, NULL);
    while (fgets(line, sizeof line, stdin) != NULL) {
        if (strncmp(line, "send ", 5) == 0) {
            const char *p = line + 5;
            while (hex_value(p[0]) >= 0 && hex_value(p[1]) >= 0 && queued < QUEUE) {
                queue[queued++] = (uint8_t)(hex_value(p[0]) * 16 + hex_value(p[1]));
                p += 2;
            }
            feed();
        } else if (strncmp(line, "run ", 4) == 0 || strncmp(line, "wait ", 5) == 0) {
            int waiting = line[0] == 'w';
            char *rest = line + (waiting ? 5 : 4);
            unsigned long wanted = waiting ? strtoul(rest, &rest, 10) : 0;
            unsigned long long until = strtoull(rest, NULL, 10);
            written = 0;
            if (until > avr->cycle) {
                avr_cycle_timer_register(avr, until - avr->cycle, stop_here, NULL);
            }
            while (avr->cycle < until && state != cpu_Done && state != cpu_Crashed
                   && !(waiting && written >= wanted)) {
                state = avr_run(avr);
            }
            avr_cycle_timer_cancel(avr, stop_here, NULL);
            printf("t %llu %s\n", (unsigned long long)avr->cycle, state_name(state));
            fflush(stdout);
        } else if (strncmp(line, "quit", 4) == 0) {
            break;
        } else {
            fprintf(stderr, "unknown command: %s", line);
            return 2;
        }
    }
    return 0;
}
