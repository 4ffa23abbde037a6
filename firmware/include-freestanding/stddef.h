/* size_t and friends for the freestanding core (see stdint.h in this folder). */
#ifndef RC_FREESTANDING_STDDEF_H
#define RC_FREESTANDING_STDDEF_H
typedef __SIZE_TYPE__ size_t;
typedef __PTRDIFF_TYPE__ ptrdiff_t;
#define NULL ((void *)0)
#define offsetof(type, member) __builtin_offsetof(type, member)
#endif
