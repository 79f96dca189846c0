/* The cart-pole rig as its firmware sees it: the Arduino Mega 2560's pins, the encoders'
 * counts, the loop's timing and the safety limits. One header; main.c takes everything from
 * here, and pendsim's simavr harness reads the same #defines to drive these pins
 * (pendsim/firmware.py). A test holds the counts and limits to the rig's parameters.
 *
 * Power up with the cart at the rail's centre and the pendulum hanging at rest: the cart
 * counts from 0 there and the pendulum from half a revolution (the rig's zero is upright). */
#ifndef PENDSIM_CARTPOLE_RIG_H
#define PENDSIM_CARTPOLE_RIG_H

/* The carriage's linear encoder: 1850 pulses over the 0.32 m travel, both edges of both
 * channels counted (x4). Channel A leads B when the cart moves towards +x.
 * Arduino pins 21 (A: PD0, INT0) and 20 (B: PD1, INT1). */
#define CART_ENCODER_INPUT PIND
#define CART_A_BIT 0
#define CART_B_BIT 1
#define CART_COUNTS_PER_TRAVEL 7400L /* m per count: 0.32 / 7400 = 43.24 µm */

/* The pivot's rotary encoder: 600 pulses per revolution, x4. Channel A leads B when θ grows.
 * Arduino pins 2 (A: PE4, INT4) and 3 (B: PE5, INT5). */
#define PENDULUM_ENCODER_INPUT PINE
#define PENDULUM_A_BIT 4
#define PENDULUM_B_BIT 5
#define PENDULUM_COUNTS_PER_REV 2400L
#define PENDULUM_BOOT_COUNT 1200L /* hanging: half a revolution from upright */

/* The motor driver (PWM + direction, 12 V): PWM on Arduino pin 11 (PB5, OC1A, Timer1 fast
 * PWM at 16 MHz / 800 = 20 kHz, 800 levels: 15 mV a level), direction on pin 8 (PH5: high
 * drives the cart towards +x). Nothing else is on port B: simavr drives a PWM pin from its
 * PORT bit whenever the port is written, which the silicon does not. */
#define MOTOR_PWM_PORT PORTB
#define MOTOR_PWM_DDR DDRB
#define MOTOR_PWM_BIT 5
#define MOTOR_DIR_PORT PORTH
#define MOTOR_DIR_DDR DDRH
#define MOTOR_DIR_BIT 5
#define PWM_TOP 799 /* ICR1: the PWM period is PWM_TOP + 1 cycles */

/* The loop: Timer2 at clk/128 in CTC mode, one sample every 16 000 cycles (1 kHz); Timer4 at
 * clk/1 counts the cycles since it, for the diagnostics. Arduino pin
 * 4 (PG5) toggles at every sample, for a scope (and for pendsim's harness). */
#define PERIOD_CYCLES 16000U
#define PERIOD_US 1000UL
#define SAMPLE_PORT PORTG
#define SAMPLE_DDR DDRG
#define SAMPLE_BIT 5

/* UART0 (the USB serial port): 1 Mbaud (U2X, UBRR0 = 1: exactly 16 MHz / 16), 8N1. A
 * sample's line is at most 51 bytes = 510 µs on the wire, inside the 1 ms period. */
#define UART_UBRR 1

/* Safety. The motor stops, and stays stopped until reset, when the cart is more than
 * RAIL_STOP_COUNTS from the centre (past 0.14 m of the 0.16 m to either end stop) or, while
 * balancing, when the pendulum is more than LOST_COUNTS from upright (past 0.5 rad).
 * Balancing starts once the pendulum has been within ARM_COUNTS of upright (0.1 rad) and the
 * cart within ARM_CART_COUNTS of the centre (0.1 m) for ARM_SAMPLES samples in a row (lift
 * it by hand). Each limit is the whole counts inside it: floor(limit / count). */
#define RAIL_STOP_COUNTS 3237L
#define LOST_COUNTS 190L
#define ARM_COUNTS 38L
#define ARM_CART_COUNTS 2312L
#define ARM_SAMPLES 100U

/* Excitation for identification (built with MODE_EXCITE): after SETTLE_SAMPLES at rest, a
 * pseudo-random binary input of ±EXCITE_LEVEL (u_q: 10 923 = 4 V), its level drawn every
 * EXCITE_HOLD samples from a 16-bit LFSR, with the cart held near the centre by
 * u_q −= EXCITE_CART_GAIN × cart count (8 per count: 68 V/m) for EXCITE_SAMPLES samples;
 * then no input. The input applied is what the log records. */
#define SETTLE_SAMPLES 500U
#define EXCITE_LEVEL 10923L
#define EXCITE_HOLD 40U
#define EXCITE_CART_GAIN 8L
#define EXCITE_SAMPLES 3000U

#endif /* PENDSIM_CARTPOLE_RIG_H */
