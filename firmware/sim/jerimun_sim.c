/*
 * jerimun_sim: run the slave firmware's ELF in simavr as an ATmega328P at 16 MHz,
 * bridge UART0 to a pseudo-terminal and record the servo pulses.
 *
 *   jerimun_sim [-p PULSES] [-e EEPROM] [-r] [-t SECONDS] [-c] [-w] [-n SEED] firmware.elf
 *
 * stdout, first line:  PTY /dev/pts/N      (the name uart_pty reports; never the
 *                                           /tmp/simavr-uart0 symlink, which parallel
 *                                           runs clobber)
 * PULSES (a file, or stdout when "-"), one line per finished pulse:
 *     <channel 1..5> <rising-edge cycle> <width in cycles>
 *   channel 1..5 = D3 (PD3), D5 (PD5), D6 (PD6), D9 (PB1), D10 (PB2); 16 cycles = 1 us;
 *   channel 6 = D13 (PB5): high while the slave handles a received line (a busy marker);
 * and one line per byte on UART0, so a test knows when in simulated time a byte arrived:
 *     R <cycle> <byte, 2 hex digits>     handed to the AVR's receiver
 *     T <cycle> <byte, 2 hex digits>     written by the firmware to its transmitter
 * and a clock line every 10 ms of simulated time:   C <cycle> 0
 * -e EEPROM  load the 1 KiB EEPROM image from this file if it exists, save it back on exit
 *            (so a test can power-cycle the "board" and see what it remembered).
 * -r         pace the simulation to the wall clock (1 simulated second = 1 s at most). Without
 *            it the simulation runs as fast as the host allows (several times real time while
 *            the firmware sleeps between interrupts); with it, a host (the Python driver) whose
 *            keep-alive runs on the wall clock sees the firmware's 500 ms watchdog as 500 ms or
 *            more: a simulation that fell behind (a busy machine) goes on at real time from
 *            where it is, it never sprints to catch up.
 * -t SECONDS stop after this much simulated time (a safety net against orphans).
 * -c         read commands on stdin, one a line, "<when> <command>": <when> is a simulated time
 *            in seconds (the command runs at that cycle; one already past runs at once) or
 *            "now"; commands, each logged when it runs as  X <cycle> <command ...>:
 *              adc <0..7> <mV>     the voltage on ADC channel (analog pin A0..A5); the
 *                                  slave senses its servo rail on A0 through a 1:2 divider,
 *                                  so "adc 0 0" is the rail cut, "adc 0 3000" a 6 V rail
 *              pin <B|C|D><bit> <0|1>   drive an input pin (the master's buttons: D2, D4)
 *            Without commands: A0 at 3000 mV (a powered servo rail), A1..A7 at 2500 mV.
 * -w         (with -c) read stdin up to a line "go" before the simulation starts, so a test's
 *            whole script is in place at cycle 0 (a scenario timed on the simulated clock)
 * -n SEED    the analog noise's seed (default: from /dev/urandom). Every conversion reads its
 *            channel's voltage plus up to +-3 mV of noise (0.6 LSB at a 5 V reference), the
 *            temperature sensor too, so the low bits of the ADC are noise, as on a real board
 *            (what a new board's default name is made from).
 *
 * The EEPROM is as slow as the chip's: after a byte write EEPE reads 1 for 3.3 ms (simavr
 * writes at once and clears it), so a firmware that waits for it waits as long as on an Uno.
 *
 * SIGTERM/SIGINT (or the parent dying) stop it: the pulse file is flushed, the EEPROM
 * saved, and the process leaves with _exit() WITHOUT uart_pty_stop(), which can hang in
 * pthread_join.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/select.h>
#include <time.h>
#include <unistd.h>

#include <simavr/avr_adc.h>
#include <simavr/avr_eeprom.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/parts/uart_pty.h>

#define F_CPU_HZ 16000000UL
#define EEPROM_BYTES 1024

static volatile sig_atomic_t stop_requested = 0;
static FILE *pulses = NULL;
static uart_pty_t pty;

typedef struct {
	int channel;              /* 1..5 */
	avr_cycle_count_t rise;   /* cycle of the rising edge, 0 = none seen yet */
	int high;
} pin_state_t;

static pin_state_t pins[6];
static avr_t *avr = NULL;

/* ---- commands on stdin (-c), analog noise, the EEPROM's write time -------------------------- */
#define MAX_CMDS 16384
typedef struct {
	avr_cycle_count_t at;
	char text[48];
} cmd_t;
static cmd_t cmds[MAX_CMDS];
static int cmd_head = 0, cmd_n = 0;
static char inbuf[8192];
static size_t inlen = 0;
static int stdin_open = 0;
static int adc_mv[8] = {3000, 2500, 2500, 2500, 2500, 2500, 2500, 2500};
static avr_irq_t *adc_irq = NULL;
static uint64_t rng = 0x9E3779B97F4A7C15ull;
static avr_cycle_count_t ee_busy_until = 0;
#define NOISE_MV 3
#define EECR_ADDR 0x3F /* ATmega328P: EECR at I/O 0x1F */
#define EEPE_BIT 1
#define EE_WRITE_CYCLES (F_CPU_HZ / 10000 * 33) /* 3.3 ms */

static uint32_t next_random(void) {
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return (uint32_t)(rng >> 16);
}

static int noisy(int mv) {
	int v = mv + (int)(next_random() % (2 * NOISE_MV + 1)) - NOISE_MV;
	return v < 0 ? 0 : (v > 5000 ? 5000 : v);
}

/* A conversion starts: its channel gets its voltage, with noise, right then. */
static void on_adc_start(struct avr_irq_t *irq, uint32_t value, void *param) {
	(void)irq;
	(void)param;
	union {
		avr_adc_mux_t mux;
		uint32_t v;
	} e = {.v = value};
	if (e.mux.kind == ADC_MUX_SINGLE && e.mux.src < 8)
		avr_raise_irq(adc_irq + e.mux.src, (uint32_t)noisy(adc_mv[e.mux.src]));
	else if (e.mux.kind == ADC_MUX_TEMP)
		avr_raise_irq(adc_irq + ADC_IRQ_TEMP, (uint32_t)noisy(314)); /* 25 degC, datasheet */
}

static void ee_write(avr_t *a, avr_io_addr_t addr, uint8_t v, void *param) {
	(void)addr;
	(void)param;
	if (v & (1 << EEPE_BIT)) /* simavr's own handler (first) wrote the byte, cleared EEPE */
		ee_busy_until = a->cycle + EE_WRITE_CYCLES;
}

static uint8_t ee_read(avr_t *a, avr_io_addr_t addr, void *param) {
	(void)param;
	uint8_t v = a->data[addr] & (uint8_t)~(1 << EEPE_BIT);
	return a->cycle < ee_busy_until ? (uint8_t)(v | (1 << EEPE_BIT)) : v;
}

static void run_command(const char *text) {
	char verb[8] = "", what[8] = "";
	int a = 0, b = 0;
	int n = sscanf(text, "%7s %7s %d", verb, what, &b);
	fprintf(pulses, "X %llu %s\n", (unsigned long long)avr->cycle, text);
	if (strcmp(verb, "adc") == 0 && n == 3) {
		a = atoi(what);
		if (a >= 0 && a < 8) {
			adc_mv[a] = b < 0 ? 0 : (b > 5000 ? 5000 : b);
			avr_raise_irq(adc_irq + a, (uint32_t)noisy(adc_mv[a]));
		}
	} else if (strcmp(verb, "pin") == 0 && n == 3 && what[0] >= 'B' && what[0] <= 'D' &&
		   what[1] >= '0' && what[1] <= '7') {
		avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(what[0]), what[1] - '0'),
			      b ? 1 : 0);
	} else {
		fprintf(stderr, "jerimun_sim: unknown command %s\n", text);
	}
}

static void queue_line(char *line) {
	char *sp = strchr(line, ' ');
	if (!sp || cmd_n >= MAX_CMDS)
		return;
	*sp = 0;
	avr_cycle_count_t at = strcmp(line, "now") == 0 ? 0 : (avr_cycle_count_t)(atof(line) * F_CPU_HZ);
	/* in time order, stable: almost always at the end */
	int i = cmd_n++;
	while (i > cmd_head && cmds[i - 1].at > at) {
		cmds[i] = cmds[i - 1];
		i--;
	}
	cmds[i].at = at;
	snprintf(cmds[i].text, sizeof cmds[i].text, "%s", sp + 1);
}

/* Read what stdin holds (non-blocking); returns 1 once a line "go" was read. */
static int read_commands(void) {
	int go = 0;
	while (stdin_open) {
		ssize_t r = read(0, inbuf + inlen, sizeof inbuf - 1 - inlen);
		if (r == 0) {
			stdin_open = 0;
			break;
		}
		if (r < 0)
			break;
		inlen += (size_t)r;
		char *start = inbuf, *nl;
		while ((nl = memchr(start, '\n', inbuf + inlen - start))) {
			*nl = 0;
			if (nl > start && nl[-1] == '\r')
				nl[-1] = 0;
			if (strcmp(start, "go") == 0)
				go = 1;
			else if (*start)
				queue_line(start);
			start = nl + 1;
		}
		inlen = (size_t)(inbuf + inlen - start);
		memmove(inbuf, start, inlen);
		if (inlen >= sizeof inbuf - 1)
			inlen = 0; /* a line too long: dropped */
		if (go)
			break;
	}
	return go;
}

static void on_signal(int sig) {
	(void)sig;
	stop_requested = 1;
}

static void on_pin(struct avr_irq_t *irq, uint32_t value, void *param) {
	(void)irq;
	pin_state_t *p = (pin_state_t *)param;
	int level = value ? 1 : 0;
	if (level == p->high)
		return;
	p->high = level;
	if (level) {
		p->rise = avr->cycle;
	} else if (p->rise) {
		fprintf(pulses, "%d %llu %llu\n", p->channel, (unsigned long long)p->rise,
			(unsigned long long)(avr->cycle - p->rise));
	}
}

static void on_uart(struct avr_irq_t *irq, uint32_t value, void *param) {
	(void)irq;
	fprintf(pulses, "%c %llu %02X\n", *(const char *)param, (unsigned long long)avr->cycle,
		value & 0xFF);
}

/* simavr's default sleep callback usleep()s for as long as the AVR sleeps; here a sleep only
 * skips the cycles (the -r pacing below keeps simulated time from running ahead). */
static void sleep_skip(avr_t *a, avr_cycle_count_t how_long) {
	(void)a;
	(void)how_long;
}

static void eeprom_io(const char *path, int save) {
	static uint8_t image[EEPROM_BYTES];
	avr_eeprom_desc_t d = {.ee = image, .offset = 0, .size = EEPROM_BYTES};
	if (save) {
		/* simavr 1.6 copies the EEPROM but answers -1 (no other module claims the ioctl):
		 * ask for its own buffer (ee = NULL) and judge by that instead */
		d.ee = NULL;
		avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &d);
		if (d.ee == NULL)
			return;
		FILE *f = fopen(path, "wb");
		if (!f)
			return;
		fwrite(d.ee, 1, EEPROM_BYTES, f);
		fclose(f);
		return;
	}
	FILE *f = fopen(path, "rb");
	if (!f)
		return; /* a blank (erased) EEPROM, as on a new board */
	size_t n = fread(image, 1, EEPROM_BYTES, f);
	fclose(f);
	if (n == EEPROM_BYTES)
		avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d);
}

static double wall_seconds(void) {
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void usage(void) {
	fprintf(stderr, "usage: jerimun_sim [-p PULSES] [-e EEPROM] [-r] [-t SECONDS] firmware.elf\n");
	exit(2);
}

int main(int argc, char **argv) {
	const char *pulse_path = "-", *eeprom_path = NULL;
	int realtime = 0, commands = 0, wait_go = 0, seeded = 0;
	double limit_s = 0;
	int opt;
	while ((opt = getopt(argc, argv, "p:e:rt:cwn:")) != -1) {
		switch (opt) {
		case 'p': pulse_path = optarg; break;
		case 'e': eeprom_path = optarg; break;
		case 'r': realtime = 1; break;
		case 't': limit_s = atof(optarg); break;
		case 'c': commands = 1; break;
		case 'w': wait_go = 1; break;
		case 'n': rng = strtoull(optarg, NULL, 0) * 0x9E3779B97F4A7C15ull + 1; seeded = 1; break;
		default: usage();
		}
	}
	if (optind != argc - 1)
		usage();
	if (!seeded) {
		FILE *ur = fopen("/dev/urandom", "rb");
		if (!ur || fread(&rng, sizeof rng, 1, ur) != 1)
			rng ^= (uint64_t)time(NULL) ^ ((uint64_t)getpid() << 32);
		if (ur)
			fclose(ur);
		rng |= 1;
	}

	prctl(PR_SET_PDEATHSIG, SIGTERM);
	signal(SIGTERM, on_signal);
	signal(SIGINT, on_signal);
	signal(SIGPIPE, SIG_IGN);

	/* simavr and uart_pty print their own chatter on stdout ("Loaded ... .text", "uart_pty_init
	 * bridge on ..."): send all of it to stderr, so our PTY line is the first line of stdout. */
	fflush(stdout);
	int real_stdout = dup(1);
	dup2(2, 1);

	elf_firmware_t fw;
	memset(&fw, 0, sizeof fw);
	if (elf_read_firmware(argv[optind], &fw) != 0) {
		fprintf(stderr, "jerimun_sim: cannot read ELF %s\n", argv[optind]);
		return 1;
	}
	/* An ELF carries no MCU name: say it. */
	strcpy(fw.mmcu, "atmega328p");
	fw.frequency = F_CPU_HZ;
	avr = avr_make_mcu_by_name(fw.mmcu);
	if (!avr) {
		fprintf(stderr, "jerimun_sim: simavr knows no atmega328p\n");
		return 1;
	}
	avr_init(avr);
	avr_load_firmware(avr, &fw);
	avr->sleep = sleep_skip;
	/* paint the SRAM, so the exit can tell how deep the stack ever went */
	for (int a = 0x100; a <= 0x8FF; a++)
		avr->data[a] = 0xA5;
	avr->frequency = F_CPU_HZ;
	avr->vcc = avr->avcc = avr->aref = 5000; /* mV: the Uno's 5 V, the ADC's reference */
	if (eeprom_path)
		eeprom_io(eeprom_path, 0);

	if (strcmp(pulse_path, "-") == 0)
		pulses = fdopen(dup(real_stdout), "w");
	else if (!(pulses = fopen(pulse_path, "w"))) {
		fprintf(stderr, "jerimun_sim: cannot write %s: %s\n", pulse_path, strerror(errno));
		return 1;
	}

	uart_pty_init(avr, &pty);
	uart_pty_connect(&pty, '0');
	fflush(stdout);
	char line[128];
	int n = snprintf(line, sizeof line, "PTY %s\n", pty.pty.slavename);
	if (write(real_stdout, line, (size_t)n) != n)
		return 1;
	if (pulses && strcmp(pulse_path, "-") == 0)
		fflush(pulses);

	/* the five servo pins, and D13 (PB5) as channel 6: the slave holds it high while it handles
	 * a line, so the log also says how long each command took */
	static const struct { char port; int bit; } map[6] = {
		{'D', 3}, {'D', 5}, {'D', 6}, {'B', 1}, {'B', 2}, {'B', 5}};
	for (int i = 0; i < 6; i++) {
		pins[i].channel = i + 1;
		avr_irq_t *irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(map[i].port), map[i].bit);
		avr_irq_register_notify(irq, on_pin, &pins[i]);
	}

	adc_irq = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, 0);
	avr_irq_register_notify(adc_irq + ADC_IRQ_OUT_TRIGGER, on_adc_start, NULL);
	for (int i = 0; i < 8; i++)
		avr_raise_irq(adc_irq + i, (uint32_t)adc_mv[i]);
	avr_register_io_write(avr, EECR_ADDR, ee_write, NULL);
	avr_register_io_read(avr, EECR_ADDR, ee_read, NULL);
	if (commands) {
		stdin_open = 1;
		if (wait_go) {
			while (stdin_open && !read_commands()) {
				fd_set fds;
				FD_ZERO(&fds);
				FD_SET(0, &fds);
				select(1, &fds, NULL, NULL, NULL);
			}
		}
		fcntl(0, F_SETFL, fcntl(0, F_GETFL) | O_NONBLOCK);
	}

	static const char rx = 'R', tx = 'T';
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT),
				on_uart, (void *)&rx);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
				on_uart, (void *)&tx);

	const avr_cycle_count_t limit = limit_s > 0 ? (avr_cycle_count_t)(limit_s * F_CPU_HZ) : 0;
	double t0 = wall_seconds(); /* wall time at simulated time 0, moved on when the simulation falls behind */
	avr_cycle_count_t next_check = 0, next_clock = 0;
	int state = cpu_Running;
	while (!stop_requested && state != cpu_Done && state != cpu_Crashed) {
		state = avr_run(avr);
		while (cmd_head < cmd_n && cmds[cmd_head].at <= avr->cycle)
			run_command(cmds[cmd_head++].text);
		if (cmd_head == cmd_n)
			cmd_head = cmd_n = 0;
		if (avr->cycle >= next_check) {
			if (commands)
				read_commands();
			next_check = avr->cycle + F_CPU_HZ / 500; /* every 2 ms of simulated time */
			if (avr->cycle >= next_clock) {
				next_clock = avr->cycle + F_CPU_HZ / 100;
				fprintf(pulses, "C %llu 0\n", (unsigned long long)avr->cycle);
			}
			fflush(pulses);
			if (limit && avr->cycle >= limit)
				break;
			if (realtime) {
				double ahead = (double)avr->cycle / F_CPU_HZ - (wall_seconds() - t0);
				if (ahead > 0.0005)
					usleep((useconds_t)(ahead * 1e6));
				else if (ahead < -0.005)
					/* fell behind (the host was busy): go on from here at real time, not
					 * faster, so that no stretch of simulated time (the firmware's 500 ms
					 * watchdog) ever passes quicker than on the wall clock, where the
					 * host's keep-alive runs; catching up would sprint through it */
					t0 += -ahead - 0.005;
			}
		}
	}
	fflush(pulses);
	if (eeprom_path)
		eeprom_io(eeprom_path, 1);
	/* the stack's high-water mark: the lowest painted byte overwritten above the static data
	 * (.data and .bss, from the ELF) */
	int bss_end = 0x100 + (int)fw.datasize + (int)fw.bsssize;
	if (bss_end > 0x100 && bss_end < 0x8FF) {
		int low = bss_end;
		while (low <= 0x8FF && avr->data[low] == 0xA5)
			low++;
		fprintf(stderr, "jerimun_sim: static RAM %d bytes, stack at most %d bytes, "
			"%d bytes never touched\n", bss_end - 0x100, 0x8FF - low + 1, low - bss_end);
	}
	if (state == cpu_Crashed)
		fprintf(stderr, "jerimun_sim: the firmware crashed at cycle %llu\n",
			(unsigned long long)avr->cycle);
	fflush(stderr);
	_exit(state == cpu_Crashed ? 3 : 0);
}
