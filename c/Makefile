# The C library of raildamp's control laws.
#   make -C c          static and shared libraries, float64 and float32
#   make -C c test     the shared test vectors (float64 to 1e-12, float32 to 1e-5) and
#                      init's status codes
#                      and the FMU's FMI 2.0 state machine (tests/fmu_states.c)
#   make -C c sanitize the same tests built with AddressSanitizer and UndefinedBehavior-
#                      Sanitizer (float-cast overflow included) and the leak check;
#                      any report fails
#   make -C c bench    step time per law in ns (median and max over the vectors)
# The compiler is $(CC) (default cc); the build goes to $(BUILD).
CC ?= cc
BUILD ?= build
CFLAGS_STRICT = -std=c99 -Wall -Wextra -Werror -pedantic -ffp-contract=off
CFLAGS ?= -O2
ALL_CFLAGS = $(CFLAGS_STRICT) $(CFLAGS) -Iinclude
VECTORS = $(wildcard vectors/*.csv)
LIB_SRC = src/raildamp.c include/raildamp.h

SANITIZE = -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all \
           -fno-omit-frame-pointer -g -O1
FMU_SRC = tests/fmu_states.c fmu/raildamp_fmu.c src/raildamp.c include/raildamp.h \
          tests/fmu/fmu_config.h
FMU_FLAGS = $(CFLAGS_STRICT) -Iinclude -Ifmi2 -Itests/fmu

.PHONY: all test sanitize bench clean

all: $(BUILD)/libraildamp_f64.a $(BUILD)/libraildamp_f32.a \
     $(BUILD)/libraildamp_f64.so $(BUILD)/libraildamp_f32.so

$(BUILD):
	mkdir -p $(BUILD)

$(BUILD)/raildamp_f64.o: $(LIB_SRC) | $(BUILD)
	$(CC) $(ALL_CFLAGS) -fPIC -c src/raildamp.c -o $@
$(BUILD)/raildamp_f32.o: $(LIB_SRC) | $(BUILD)
	$(CC) $(ALL_CFLAGS) -DRD_FLOAT32 -fPIC -c src/raildamp.c -o $@

$(BUILD)/libraildamp_%.a: $(BUILD)/raildamp_%.o
	ar rcs $@ $<
$(BUILD)/libraildamp_%.so: $(BUILD)/raildamp_%.o
	$(CC) -shared $< -o $@ -lm

$(BUILD)/run_vectors_f64: tests/run_vectors.c tests/vectors.h $(BUILD)/libraildamp_f64.a
	$(CC) $(ALL_CFLAGS) tests/run_vectors.c $(BUILD)/libraildamp_f64.a -o $@ -lm
$(BUILD)/run_vectors_f32: tests/run_vectors.c tests/vectors.h $(BUILD)/libraildamp_f32.a
	$(CC) $(ALL_CFLAGS) -DRD_FLOAT32 tests/run_vectors.c $(BUILD)/libraildamp_f32.a -o $@ -lm
$(BUILD)/bench_f64: tests/bench.c tests/vectors.h $(BUILD)/libraildamp_f64.a
	$(CC) $(ALL_CFLAGS) tests/bench.c $(BUILD)/libraildamp_f64.a -o $@ -lm
$(BUILD)/bench_f32: tests/bench.c tests/vectors.h $(BUILD)/libraildamp_f32.a
	$(CC) $(ALL_CFLAGS) -DRD_FLOAT32 tests/bench.c $(BUILD)/libraildamp_f32.a -o $@ -lm

$(BUILD)/fmu_states: $(FMU_SRC) | $(BUILD)
	$(CC) $(FMU_FLAGS) $(CFLAGS) tests/fmu_states.c fmu/raildamp_fmu.c src/raildamp.c -o $@ -lm

$(BUILD)/asan_vectors_f64: tests/run_vectors.c tests/vectors.h $(LIB_SRC) | $(BUILD)
	$(CC) $(CFLAGS_STRICT) $(SANITIZE) -Iinclude tests/run_vectors.c src/raildamp.c -o $@ -lm
$(BUILD)/asan_vectors_f32: tests/run_vectors.c tests/vectors.h $(LIB_SRC) | $(BUILD)
	$(CC) $(CFLAGS_STRICT) $(SANITIZE) -DRD_FLOAT32 -Iinclude tests/run_vectors.c src/raildamp.c \
		-o $@ -lm
$(BUILD)/asan_fmu_states: $(FMU_SRC) | $(BUILD)
	$(CC) $(FMU_FLAGS) $(SANITIZE) tests/fmu_states.c fmu/raildamp_fmu.c src/raildamp.c -o $@ -lm

test: all $(BUILD)/run_vectors_f64 $(BUILD)/run_vectors_f32 $(BUILD)/fmu_states
	$(BUILD)/run_vectors_f64 $(VECTORS)
	$(BUILD)/run_vectors_f32 $(VECTORS)
	$(BUILD)/fmu_states

sanitize: $(BUILD)/asan_vectors_f64 $(BUILD)/asan_vectors_f32 $(BUILD)/asan_fmu_states
	$(BUILD)/asan_vectors_f64 $(VECTORS)
	$(BUILD)/asan_vectors_f32 $(VECTORS)
	$(BUILD)/asan_fmu_states

bench: $(BUILD)/bench_f64 $(BUILD)/bench_f32
	$(BUILD)/bench_f64 $(VECTORS)
	$(BUILD)/bench_f32 $(VECTORS)

clean:
	rm -rf $(BUILD)
