# The examples against an installed tribodyn, through pkg-config:
#   make -C examples            (PKG_CONFIG_PATH=PREFIX/lib/pkgconfig when
#                                tribodyn is not installed under /usr)
# (not part of tribodyn's own build; scripts/check-install runs them)
ifeq ($(filter clean,$(MAKECMDGOALS)),)
ifneq ($(shell pkg-config --exists tribodyn && echo found),found)
$(error pkg-config does not find tribodyn: set PKG_CONFIG_PATH=PREFIX/lib/pkgconfig)
endif
endif

CC ?= cc
CFLAGS ?= -O2
CFLAGS += -std=c11 -Wall -Wextra -Werror $(shell pkg-config --cflags tribodyn)
LDLIBS += $(shell pkg-config --libs tribodyn)

EXAMPLES = enhanced_table1 ehl_contact

all: $(EXAMPLES)

$(EXAMPLES): %: %.c
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(LDLIBS)

clean:
	rm -f $(EXAMPLES)

.PHONY: all clean
