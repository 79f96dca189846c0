/* pendsim's simavr harness: one AVR firmware, its UART0 driven from stdin, every byte it
 * sends reported with the CPU cycle at which it was written to UDR0.
 *
 *   pendsim-simavr MCU FREQUENCY FIRMWARE.elf
 *
 * Commands on stdin, one per line:
 *   send HEX      queue these bytes for the firmware's UART0 receiver (the AVR takes them at
 *                 its baud rate: simavr times each received byte)
 *   run CYCLE     run the AVR until its cycle counter reaches CYCLE (or it stops); then print
 *                 "o CYCLE BYTE" for each byte it wrote to UDR0 meanwhile, and
 *                 "t CYCLE STATE PC" (PC in hex, a byte address)
 *   wait N CYCLE  the same, stopping as soon as N bytes have been written since the command
 *   quit
 * STATE is "running", "done" (the firmware slept with interrupts off) or "crashed".
 *
 * For a firmware on its rig's pins (pendsim/firmware.py):
 *   edges C PB L …  schedule input-pin changes: at cycle C, pin B of port P to level L (0/1),
 *                   e.g. "edges 160000 E41 160420 E51"; cycles in order, applied exactly then
 *   driver PB PB    an H-bridge on these output pins (PWM, direction): each run then prints
 *                   "m PLUS MINUS", the cycles the PWM pin was high with the direction pin
 *                   high (the motor at +supply) and low (at −supply)
 *   watch PB        each run then prints "w CHANGES LAST": this output pin's changes during
 *                   the run and the cycle of the last one (0: none)
 *   uart bulk       each run prints "u HEX" (the bytes written to UDR0 during it) instead of
 *                   one "o" line per byte
 *   uart pty        the same, and the bytes go to a pseudo-terminal too, as a USB serial
 *                   port would appear; prints "pty PATH"
 *   peek ADDR N     prints "k HEX": N bytes of data memory from ADDR (ELF address − 0x800000)
 * Built by pendsim (cc, libsimavr); see pendsim/avr/__init__.py. */
#define _DEFAULT_SOURCE
#define _XOPEN_SOURCE 600
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "avr_ioport.h"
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

#define EDGES 65536
static struct {
    avr_cycle_count_t cycle;
    avr_irq_t *pin;
    uint8_t level;
} edges[EDGES];
static size_t edge_head, edge_tail;

enum { UART_LINES, UART_BULK, UART_PTY };
static int uart_mode = UART_LINES;
static int pty_fd = -1, pty_slave = -1;
static uint8_t bulk[1 << 20];
static size_t bulked;

static avr_irq_t *pwm_pin, *dir_pin;
static int pwm_level, dir_level;
static avr_cycle_count_t driven_since;
static unsigned long long plus_cycles, minus_cycles;

static avr_irq_t *watched;
static unsigned long changes;
static avr_cycle_count_t last_change;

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
    uint8_t byte = (uint8_t)(value & 0xff);
    (void)irq;
    (void)param;
    if (uart_mode == UART_LINES) {
        printf("o %llu %u\n", (unsigned long long)avr->cycle, (unsigned)byte);
    } else {
        if (bulked < sizeof bulk) {
            bulk[bulked++] = byte;
        }
        if (uart_mode == UART_PTY && write(pty_fd, &byte, 1) != 1) {
            /* nobody reading and the pty's buffer full: the byte is lost, as on a port */
        }
    }
    ++written;
}

static avr_cycle_count_t apply_edges(struct avr_t *avr_, avr_cycle_count_t when, void *param)
{
    (void)when;
    (void)param;
    while (edge_tail != edge_head && edges[edge_tail].cycle <= avr_->cycle) {
        avr_raise_irq(edges[edge_tail].pin, edges[edge_tail].level);
        edge_tail = (edge_tail + 1) % EDGES;
    }
    return edge_tail != edge_head ? edges[edge_tail].cycle : 0;
}

static avr_irq_t *pin_irq(const char *name)
{
    if (name[0] < 'A' || name[0] > 'L' || name[1] < '0' || name[1] > '7') {
        return NULL;
    }
    return avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(name[0]), name[1] - '0');
}

static void drive_account(void)
{
    if (pwm_level) {
        if (dir_level) {
            plus_cycles += avr->cycle - driven_since;
        } else {
            minus_cycles += avr->cycle - driven_since;
        }
    }
    driven_since = avr->cycle;
}

static void on_pwm(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    drive_account();
    pwm_level = (int)(value & 1);
}

static void on_dir(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)param;
    drive_account();
    dir_level = (int)(value & 1);
}

static void on_watched(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    (void)value;
    (void)param;
    ++changes;
    last_change = avr->cycle;
}

static int open_pty(void)
{
    struct termios raw;
    pty_fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (pty_fd < 0 || grantpt(pty_fd) != 0 || unlockpt(pty_fd) != 0) {
        return -1;
    }
    /* held open here, so that bytes wait in the pty until a reader opens it */
    pty_slave = open(ptsname(pty_fd), O_RDWR | O_NOCTTY);
    if (pty_slave < 0 || tcgetattr(pty_slave, &raw) != 0) {
        return -1;
    }
    cfmakeraw(&raw);
    tcsetattr(pty_slave, TCSANOW, &raw);
    fcntl(pty_fd, F_SETFL, fcntl(pty_fd, F_GETFL) | O_NONBLOCK);
    return 0;
}

static void hex_line(char kind, const uint8_t *bytes, size_t n)
{
    size_t i;
    putchar(kind);
    putchar(' ');
    for (i = 0; i < n; ++i) {
        printf("%02x", bytes[i]);
    }
    putchar('\n');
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
    static char line[1 << 20];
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
            if (pwm_pin != NULL) {
                drive_account();
                printf("m %llu %llu\n", plus_cycles, minus_cycles);
                plus_cycles = minus_cycles = 0;
            }
            if (watched != NULL) {
                printf("w %lu %llu\n", changes, (unsigned long long)last_change);
                changes = 0;
                last_change = 0;
            }
            if (uart_mode != UART_LINES) {
                hex_line('u', bulk, bulked);
                bulked = 0;
            }
            printf("t %llu %s %x\n", (unsigned long long)avr->cycle, state_name(state), (unsigned)avr->pc);
            fflush(stdout);
        } else if (strncmp(line, "edges ", 6) == 0) {
            char *p = line + 6;
            int was_empty = edge_tail == edge_head;
            for (;;) {
                char *end;
                unsigned long long cycle = strtoull(p, &end, 10);
                avr_irq_t *pin;
                if (end == p) {
                    break;
                }
                while (*end == ' ') {
                    ++end;
                }
                pin = pin_irq(end);
                if (pin == NULL || (end[2] != '0' && end[2] != '1')
                    || (edge_head + 1) % EDGES == edge_tail) {
                    fprintf(stderr, "bad or too many edges: %s", line);
                    return 2;
                }
                edges[edge_head].cycle = cycle;
                edges[edge_head].pin = pin;
                edges[edge_head].level = (uint8_t)(end[2] - '0');
                edge_head = (edge_head + 1) % EDGES;
                p = end + 3;
            }
            if (was_empty && edge_tail != edge_head) {
                avr_cycle_count_t at = edges[edge_tail].cycle;
                avr_cycle_timer_register(avr, at > avr->cycle ? at - avr->cycle : 1, apply_edges,
                                         NULL);
            }
        } else if (strncmp(line, "driver ", 7) == 0) {
            pwm_pin = pin_irq(line + 7);
            dir_pin = pin_irq(line + 10);
            if (pwm_pin == NULL || dir_pin == NULL) {
                fprintf(stderr, "bad driver pins: %s", line);
                return 2;
            }
            avr_irq_register_notify(pwm_pin, on_pwm, NULL);
            avr_irq_register_notify(dir_pin, on_dir, NULL);
            driven_since = avr->cycle;
        } else if (strncmp(line, "watch ", 6) == 0) {
            watched = pin_irq(line + 6);
            if (watched == NULL) {
                fprintf(stderr, "bad pin: %s", line);
                return 2;
            }
            avr_irq_register_notify(watched, on_watched, NULL);
        } else if (strncmp(line, "uart bulk", 9) == 0) {
            uart_mode = UART_BULK;
        } else if (strncmp(line, "uart pty", 8) == 0) {
            if (open_pty() != 0) {
                fprintf(stderr, "cannot open a pseudo-terminal: %s\n", strerror(errno));
                return 2;
            }
            uart_mode = UART_PTY;
            printf("pty %s\n", ptsname(pty_fd));
            fflush(stdout);
        } else if (strncmp(line, "peek ", 5) == 0) {
            char *end;
            unsigned long address = strtoul(line + 5, &end, 0);
            unsigned long n = strtoul(end, NULL, 0);
            if (address + n > (unsigned long)avr->ramend + 1) {
                fprintf(stderr, "peek beyond RAM: %s", line);
                return 2;
            }
            hex_line('k', avr->data + address, n);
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
