/*
 * teleop_master_sim: the master bench's firmware in simavr, its pots driven from stdin.
 *
 *   teleop_master_sim [-f] firmware.elf   (built and run by bench/bench_teleop.py)
 *
 * An ATmega328P at 16 MHz, paced to the wall clock (as jerimun_sim -r: it never sprints to
 * catch up), UART0 bridged to a pseudo-terminal. stdout, first line: "PTY /dev/pts/N". Then:
 *   stdin  "<channel 0..4> <millivolts>\n"  sets ADC input A<channel> (AVCC = AREF = 5 V);
 *   stdout "A <cycle> <channel> <millivolts>\n" when the new voltage is in place, and
 *          "T <cycle> <byte, 2 hex digits>\n" for each byte the firmware writes to its UART.
 * -f: free-running, not paced to the wall clock (as fast as the host runs it; the smoke test
 * tests/test_bench_teleop.py, which reads every time off the cycle counts, uses it).
 * The e-stop (D2) and ENABLE (D4) buttons are held released (high). SIGTERM ends it with _exit
 * (uart_pty_stop can hang in pthread_join). Not part of the kit: a benchmark's instrument.
 */
#define _GNU_SOURCE
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/parts/uart_pty.h>

#define F_CPU_HZ 16000000UL

static volatile sig_atomic_t stop_requested = 0;
static void on_signal(int sig) { (void)sig; stop_requested = 1; }

static FILE *out = NULL;
static avr_t *avr = NULL;

static void on_tx(struct avr_irq_t *irq, uint32_t value, void *param) {
	(void)irq;
	(void)param;
	fprintf(out, "T %llu %02X\n", (unsigned long long)avr->cycle, value & 0xFF);
}

static double wall_seconds(void) {
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
	int paced = 1;
	if (argc == 3 && strcmp(argv[1], "-f") == 0) {
		paced = 0;
		argv++;
		argc--;
	}
	if (argc != 2) {
		fprintf(stderr, "usage: teleop_master_sim [-f] firmware.elf\n");
		return 2;
	}
	prctl(PR_SET_PDEATHSIG, SIGTERM);
	signal(SIGTERM, on_signal);
	signal(SIGINT, on_signal);
	signal(SIGPIPE, SIG_IGN);
	fflush(stdout);
	int real_stdout = dup(1);
	dup2(2, 1); /* simavr's chatter to stderr: our PTY line comes first on stdout */
	out = fdopen(real_stdout, "w");

	elf_firmware_t fw;
	memset(&fw, 0, sizeof fw);
	if (elf_read_firmware(argv[1], &fw) != 0) {
		fprintf(stderr, "teleop_master_sim: cannot read ELF %s\n", argv[1]);
		return 1;
	}
	strcpy(fw.mmcu, "atmega328p");
	fw.frequency = F_CPU_HZ;
	avr = avr_make_mcu_by_name(fw.mmcu);
	if (!avr)
		return 1;
	avr_init(avr);
	avr_load_firmware(avr, &fw);
	avr->frequency = F_CPU_HZ;
	avr->vcc = avr->avcc = avr->aref = 5000;

	uart_pty_t pty;
	uart_pty_init(avr, &pty);
	uart_pty_connect(&pty, '0');
	fflush(stdout);
	fprintf(out, "PTY %s\n", pty.pty.slavename);
	fflush(out);

	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
				on_tx, NULL);
	avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 2), 1);
	avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 4), 1);
	for (int ch = 0; ch < 5; ch++)
		avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + ch), 2500);

	fcntl(0, F_SETFL, fcntl(0, F_GETFL) | O_NONBLOCK);
	char buf[256];
	size_t have = 0;
	double t0 = wall_seconds();
	avr_cycle_count_t next_check = 0;
	int state = cpu_Running;
	while (!stop_requested && state != cpu_Done && state != cpu_Crashed) {
		state = avr_run(avr);
		if (avr->cycle < next_check)
			continue;
		next_check = avr->cycle + F_CPU_HZ / 2000; /* every 0.5 ms of simulated time */
		fflush(out);
		ssize_t n = read(0, buf + have, sizeof buf - 1 - have);
		if (n > 0)
			have += (size_t)n;
		else if (n == 0)
			break; /* the bench went away */
		char *nl;
		while ((nl = memchr(buf, '\n', have)) != NULL) {
			*nl = 0;
			int ch, mv;
			if (sscanf(buf, "%d %d", &ch, &mv) == 2 && ch >= 0 && ch < 5) {
				avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + ch),
					      (uint32_t)mv);
				fprintf(out, "A %llu %d %d\n", (unsigned long long)avr->cycle, ch, mv);
				fflush(out);
			}
			size_t used = (size_t)(nl - buf) + 1;
			memmove(buf, nl + 1, have - used);
			have -= used;
		}
		if (!paced)
			continue;
		double ahead = (double)avr->cycle / F_CPU_HZ - (wall_seconds() - t0);
		if (ahead > 0.0005)
			usleep((useconds_t)(ahead * 1e6));
		else if (ahead < -0.005)
			t0 += -ahead - 0.005;
	}
	fflush(out);
	_exit(0);
}
