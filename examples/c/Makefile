# The observer in C and C++, built from vibtool's own kernel source (no copy).
#
#   make                 observe_csv (C99), the default
#   make admittance_loop the C++ fixed-rate loop that scales a gain by eta (eq. 14)
#   make sanitized       both with -fsanitize=address,undefined, as *_sanitized
#   make bench_step      what one step costs (ns), against a 1 kHz loop's 1 ms
#   make BUILD=/tmp/x    build somewhere else
#
# -ffp-contract=off and no -ffast-math: the kernel's results are then vibtool's bits
# (vibtool/observer/csrc/vibtool_observer.c says why).

KERNEL = ../../vibtool/observer/csrc
BUILD ?= .
CC ?= cc
CXX ?= c++
KFLAGS = -O2 -ffp-contract=off -I$(KERNEL)
CFLAGS ?= -std=c99 -Wall -Wextra -pedantic
CXXFLAGS ?= -std=c++17 -Wall -Wextra -pedantic
SANITIZE = -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all

all: $(BUILD)/observe_csv

$(BUILD)/observe_csv: observe_csv.c $(KERNEL)/vibtool_observer.c $(KERNEL)/vibtool_observer.h
	$(CC) $(CFLAGS) $(KFLAGS) -o $@ observe_csv.c $(KERNEL)/vibtool_observer.c -lm

admittance_loop: $(BUILD)/admittance_loop
$(BUILD)/admittance_loop: admittance_loop.cpp $(KERNEL)/vibtool_observer.c $(KERNEL)/vibtool_observer.h
	$(CC) $(CFLAGS) $(KFLAGS) -c -o $(BUILD)/vibtool_observer.o $(KERNEL)/vibtool_observer.c
	$(CXX) $(CXXFLAGS) $(KFLAGS) -o $@ admittance_loop.cpp $(BUILD)/vibtool_observer.o -lm

bench_step: $(BUILD)/bench_step
$(BUILD)/bench_step: bench_step.c $(KERNEL)/vibtool_observer.c $(KERNEL)/vibtool_observer.h
	$(CC) $(CFLAGS) $(KFLAGS) -o $@ bench_step.c $(KERNEL)/vibtool_observer.c -lm

sanitized: $(BUILD)/observe_csv_sanitized $(BUILD)/admittance_loop_sanitized
$(BUILD)/observe_csv_sanitized: observe_csv.c $(KERNEL)/vibtool_observer.c $(KERNEL)/vibtool_observer.h
	$(CC) $(CFLAGS) $(KFLAGS) $(SANITIZE) -o $@ observe_csv.c $(KERNEL)/vibtool_observer.c -lm
$(BUILD)/admittance_loop_sanitized: admittance_loop.cpp $(KERNEL)/vibtool_observer.c $(KERNEL)/vibtool_observer.h
	$(CC) $(CFLAGS) $(KFLAGS) $(SANITIZE) -c -o $(BUILD)/vibtool_observer_san.o $(KERNEL)/vibtool_observer.c
	$(CXX) $(CXXFLAGS) $(KFLAGS) $(SANITIZE) -o $@ admittance_loop.cpp $(BUILD)/vibtool_observer_san.o -lm

clean:
	rm -f $(BUILD)/observe_csv $(BUILD)/admittance_loop $(BUILD)/bench_step $(BUILD)/*_sanitized $(BUILD)/*.o

.PHONY: all admittance_loop bench_step sanitized clean
