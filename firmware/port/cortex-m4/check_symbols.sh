#!/bin/sh
# ringclimb Cortex-M4 port — prove what the firmware does not use.  Fails (exit 1) when:
#   1. any object or image names a floating-point helper (soft-float __aeabi_f*/__aeabi_d*,
#      __aeabi_[i|u|l|ul]2f/2d, libgcc __addsf3/__muldf3/__floatsisf/__fixdfsi/... ) or a libm name;
#   2. any object or image names a heap function (malloc, free, calloc, realloc, _sbrk, ...);
#   3. the core objects need anything but each other and the allowed external symbols
#      CORE_EXTERNAL: libgcc's integer helpers and the four mem* functions GCC may emit for
#      structure copies (provided by the port's rc_cm4_libc.c, not by a libc);
#   4. an image defines a global symbol that comes neither from our objects nor from the linker
#      script nor from the allowed libgcc integer helpers (LIBGCC_ALLOWED): no newlib, nothing else;
#   5. an image contains a floating-point (VFP) instruction.
# Usage: NM=arm-none-eabi-nm OBJDUMP=arm-none-eabi-objdump \
#          check_symbols.sh CORE_OBJ... -- OTHER_OBJ... -- IMAGE...
# Prints the external symbols the core and the images use (the build keeps it as symbols.txt).
set -eu

NM=${NM:-arm-none-eabi-nm}
OBJDUMP=${OBJDUMP:-arm-none-eabi-objdump}

FLOAT_RE='^__aeabi_([fd][a-z0-9]*|[iu]l?2[fd]|ul2[fd]|l2[fd])$|^__[a-z]+[sdtxh]f[0-9]$|^__(float|fix)[a-z]*$|^(sqrtf?|sinf?|cosf?|tanf?|atan2f?|atanf?|acosf?|asinf?|expf?|logf?|powf?|fabsf?|floorf?|ceilf?|roundf?|fmodf?|hypotf?)$'
HEAP_RE='^_?(malloc|free|calloc|realloc|reallocf|memalign|aligned_alloc|posix_memalign|valloc|pvalloc|sbrk|_sbrk|_sbrk_r|_malloc_r|_free_r|_calloc_r|_realloc_r|__malloc_lock|__malloc_unlock)$'
INT_HELPERS='__aeabi_(ldivmod|uldivmod|lmul|llsl|llsr|lasr|lcmp|ulcmp|idiv|uidiv|idivmod|uidivmod)'
CORE_EXTERNAL_RE="^(${INT_HELPERS}|memcpy|memset|memmove|memcmp)\$"
LIBGCC_ALLOWED_RE="^(${INT_HELPERS}|__aeabi_(ldiv0|idiv0)|__(u?divmoddi4|u?divdi3|u?moddi3|u?divsi3|u?modsi3|clz[sd]i2|ctz[sd]i2|muldi3|ashldi3|ashrdi3|lshrdi3|cmpdi2|ucmpdi2|negdi2)|__gnu_u?ldivmod_helper)\$"
LINKER_RE='^__(stack_size|stack_bottom|stack_top|flash_budget|ram_budget|flash_used|ram_used|data_start|data_end|data_load|bss_start|bss_end)$'

core=""
other=""
images=""
part=0
for arg in "$@"; do
    if [ "$arg" = "--" ]; then
        part=$((part + 1))
        continue
    fi
    case $part in
        0) core="$core $arg" ;;
        1) other="$other $arg" ;;
        *) images="$images $arg" ;;
    esac
done
[ -n "$core" ] && [ -n "$images" ] || { echo "usage: $0 CORE_OBJ... -- OBJ... -- IMAGE..." >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { echo "check_symbols: $*" >&2; fail=1; }

# every name in every file, defined or not
# shellcheck disable=SC2086
$NM -A $core $other $images | awk '{print $NF}' | sort -u > "$tmp/all"

if grep -E "$FLOAT_RE" "$tmp/all" > "$tmp/float"; then
    bad "floating point symbols: $(tr '\n' ' ' < "$tmp/float")"
fi
if grep -E "$HEAP_RE" "$tmp/all" > "$tmp/heap"; then
    bad "heap symbols: $(tr '\n' ' ' < "$tmp/heap")"
fi

# 3. the core's external needs
# shellcheck disable=SC2086
$NM -u $core | awk 'NF>=2 {print $NF}' | sort -u > "$tmp/core_undef"
# shellcheck disable=SC2086
$NM --defined-only -g $core | awk 'NF>=3 {print $3}' | sort -u > "$tmp/core_def"
comm -23 "$tmp/core_undef" "$tmp/core_def" > "$tmp/core_ext"
if grep -vE "$CORE_EXTERNAL_RE" "$tmp/core_ext" > "$tmp/core_bad"; then
    bad "the core objects need symbols outside the allowed list: $(tr '\n' ' ' < "$tmp/core_bad")"
fi

# 4. where every global symbol of each image comes from
# shellcheck disable=SC2086
$NM --defined-only -g $core $other | awk 'NF>=3 {print $3}' | sort -u > "$tmp/ours"
: > "$tmp/libgcc_used"
for img in $images; do
    if [ -n "$($NM -u "$img")" ]; then
        bad "$img has undefined symbols: $($NM -u "$img" | tr '\n' ' ')"
    fi
    $NM --defined-only -g "$img" | awk 'NF>=3 {print $3}' | sort -u > "$tmp/img"
    comm -23 "$tmp/img" "$tmp/ours" | grep -vE "$LINKER_RE" > "$tmp/foreign" || true
    if grep -vE "$LIBGCC_ALLOWED_RE" "$tmp/foreign" > "$tmp/foreign_bad"; then
        bad "$img links symbols from outside the firmware and the allowed libgcc helpers: $(tr '\n' ' ' < "$tmp/foreign_bad")"
    fi
    cat "$tmp/foreign" >> "$tmp/libgcc_used"
    # 5. no VFP instruction: every Thumb mnemonic starting with 'v' is a floating-point one.
    #    An instruction line is "addr:<TAB>mnemonic<TAB>operands"; tables in flash print as
    #    "addr:<TAB>ascii-dump" (no operand field), which must not count however it spells.
    if $OBJDUMP -d --no-show-raw-insn "$img" \
        | awk -F'\t' 'NF>=3 && $2 ~ /^v[a-z0-9]+(\.[a-z0-9]+)*[ ]*$/ {print}' > "$tmp/vfp" \
        && [ -s "$tmp/vfp" ]; then
        bad "$img contains floating point instructions: $(head -n 3 "$tmp/vfp" | tr '\n' ' ')"
    fi
done

echo "core external symbols: $(tr '\n' ' ' < "$tmp/core_ext")"
echo "libgcc helpers linked: $(sort -u "$tmp/libgcc_used" | tr '\n' ' ')"
if [ "$fail" -ne 0 ]; then
    exit 1
fi
echo "floating point symbols: none; heap symbols: none; VFP instructions: none"
echo "check_symbols: OK (no float, no heap, no libc beyond the port's mem*)"
