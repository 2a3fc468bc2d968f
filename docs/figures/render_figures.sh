#!/usr/bin/env bash
# Regenerate the paper's automaton figures (dos Santos et al., CCA 2006, Figs. 2 and 3):
#   docs/figures/fig3_three_states.svg  three kinematic states q0, q1, q3 (β, α, π)
#   docs/figures/fig2_four_states.svg   four kinematic states q0..q3 (β, α, θ, π)
# drawn with `hybrid diagram --detail labels` (location names on the nodes, Greek labels on
# the edges, as in the paper).
#
# The robot case-study specs are used when they exist, else the generic specs of the same
# shape. Override with FIG3_SPEC=... FIG2_SPEC=...; DETAIL=full draws flows and invariants
# too; PNG=1 also writes PNG previews (fig*.png, not committed) next to the SVGs.
#   docs/figures/render_figures.sh
#   FIG3_SPEC=specs/fig3_three_states.yaml PNG=1 docs/figures/render_figures.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

pick() {  # pick PREFERRED FALLBACK: the first spec file that exists
  if [[ -f "$1" ]]; then echo "$1"; else echo "$2"; fi
}
FIG3_SPEC=${FIG3_SPEC:-$(pick specs/fig3_three_states.yaml specs/diagram_fig3_shape.yaml)}
FIG2_SPEC=${FIG2_SPEC:-$(pick specs/fig2_four_states.yaml specs/diagram_fig2_shape.yaml)}
DETAIL=${DETAIL:-labels}
OUT=docs/figures

for pair in "fig3_three_states:$FIG3_SPEC" "fig2_four_states:$FIG2_SPEC"; do
  name=${pair%%:*}
  spec=${pair#*:}
  hybrid diagram "$spec" -o "$OUT/$name.svg" --detail "$DETAIL"
  echo "$OUT/$name.svg  <- $spec (--detail $DETAIL)"
  if [[ "${PNG:-0}" == 1 ]]; then
    hybrid diagram "$spec" -o "$OUT/$name.png" --detail "$DETAIL"
    echo "$OUT/$name.png  <- $spec (--detail $DETAIL)"
  fi
done
