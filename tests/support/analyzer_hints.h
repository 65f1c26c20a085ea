/* Read by clang-tidy alone: scripts/lint includes it before every file.
 * cmocka 1.1.5 declares _fail, which every failed assertion calls, without
 * noreturn, so the analyzer would go on past a failed check and report what
 * the test does after it. Harmless for the files that do not use cmocka. */
#ifndef TD_ANALYZER_HINTS_H
#define TD_ANALYZER_HINTS_H

/* NOLINTNEXTLINE(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp): cmocka's name */
void _fail(const char *file, int line) __attribute__((noreturn));

#endif
