# Builds the C example contact plugin against ../include/rover_contact.h.
#   make                 -> libcontact_plugin_c_example.so (Linux)
#   make CC=x86_64-w64-mingw32-gcc LIB=contact_plugin_c_example.dll
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic
LIB ?= libcontact_plugin_c_example.so

$(LIB): linear_slip_rr.c ../include/rover_contact.h
	$(CC) $(CFLAGS) -shared -fPIC -I../include linear_slip_rr.c -lm -o $@

clean:
	rm -f $(LIB)

.PHONY: clean
