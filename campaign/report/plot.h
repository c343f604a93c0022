/*
 * plot.h -- gnuplot output of the campaign workflow.  A plot is a gnuplot
 * script written next to its data (so a user can restyle and re-run it) and,
 * when gnuplot is installed, run once to make the images.  Missing gnuplot is
 * not an error: the script and data stay, and 'note' says what was skipped.
 * Nothing here prints.
 */
#ifndef PMOPT_PLOT_H
#define PMOPT_PLOT_H

#include <stdbool.h>

#include "pmo_status.h"

/* true when a 'gnuplot' program can be run. */
bool pmopt_gnuplot_available(void);

/* Writes DIR/NAME.gp with 'script' (which reads its data relative to DIR and
 * sets its own output, e.g. "NAME.png") and runs gnuplot in DIR.  Returns
 * true when the plot was made; otherwise 'note' (may be NULL) says why in one
 * line. */
bool pmopt_gnuplot(const char *dir, const char *name, const char *script, pmo_err *note);

/* Writes DIR/NAME.gp, which draws 'body' (gnuplot commands, any multiplot
 * included) once to NAME.png (pngcairo) and once to NAME.svg, W x H pixels,
 * and runs it as pmopt_gnuplot does.  Returns true when both files were
 * made; otherwise 'note' (may be NULL) says why. */
bool pmopt_gnuplot_png_svg(const char *dir, const char *name, int width, int height,
                           const char *body, pmo_err *note);

/* The section-4 plots (figs 9-13) from the traces that 'pmopt verify --out DIR'
 * wrote; each plot is skipped when its CSV is absent.  true when every plot
 * whose CSV is there was made (else 'note' says why). */
bool pmopt_plot_verify(const char *dir, pmo_err *note);

#endif /* PMOPT_PLOT_H */
