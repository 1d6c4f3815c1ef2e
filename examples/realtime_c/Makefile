# The generated controller period at 1 kHz against the generated plant.
#
#   make run                       # generate pera3-circle-exp, build, run 3 s at 1 kHz
#   make run SCENARIO=pera5-circle-exp SECONDS=5 RATE=500
#   make sanitize                  # the same under ASan + UBSan
#   make OUT=/tmp/rt ...           # build somewhere else
SCENARIO ?= pera3-circle-exp
PYTHON ?= ../../.venv/bin/python
OUT ?= build
SECONDS ?= 3
RATE ?= 1000
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -O2
SANFLAGS ?= -std=c99 -Wall -Wextra -Werror -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
LDLIBS ?= -lm

.PHONY: all run sanitize clean
all: $(OUT)/realtime

$(OUT)/gen/controller.h: generate.py
	$(PYTHON) generate.py $(SCENARIO) $(OUT)/gen

$(OUT)/realtime: main.c $(OUT)/gen/controller.h
	$(CC) $(CFLAGS) -I$(OUT)/gen main.c $(OUT)/gen/controller.c -o $@ $(LDLIBS)

$(OUT)/realtime-san: main.c $(OUT)/gen/controller.h
	$(CC) $(SANFLAGS) -I$(OUT)/gen main.c $(OUT)/gen/controller.c -o $@ $(LDLIBS)

run: $(OUT)/realtime
	$(OUT)/realtime $(SECONDS) $(RATE)

sanitize: $(OUT)/realtime-san
	$(OUT)/realtime-san $(SECONDS) $(RATE)

clean:
	rm -rf $(OUT)
