# Shared by the plot.gp of every figure: colours and symbols of the paper's Figs. 2-4.
# Mean solid fraction of a concave run -> colour (the paper's 0.53, 0.55, 0.57).
# The design study's flows (Fig. D) add 0.52 (dark violet) and 0.58 (red).
phi_colour(phi) = abs(phi - 0.53) < 1e-3 ? "#8E44AD" : abs(phi - 0.55) < 1e-3 ? "#16A085" : \
                  abs(phi - 0.57) < 1e-3 ? "#E67E22" : abs(phi - 0.52) < 1e-3 ? "#4A235A" : \
                  abs(phi - 0.58) < 1e-3 ? "#C0392B" : "#808080"
# g -> open symbol (cairo point types): pentagon 1e-7, circle 1e-6, diamond 2e-6,
# downward triangle 3e-6, star 5e-6, upward triangle 1e-5.
near(a, b) = abs(a / b - 1.0) < 1e-3
g_symbol(g) = near(g, 1e-7) ? 14 : near(g, 1e-6) ? 6 : near(g, 2e-6) ? 12 : near(g, 3e-6) ? 10 : \
              near(g, 5e-6) ? 3 : near(g, 1e-5) ? 8 : 1
homogeneous_colour = "#0000CC"
homogeneous_symbol = 5
# Dark blue to yellow, a viridis-like ramp (Figs. 1 and 2).
set palette defined (0 "#440154", 0.25 "#3B528B", 0.5 "#21908C", 0.75 "#5DC863", 1 "#FDE725")
viridis(f) = f < 0.25 ? mix("#440154", "#3B528B", f / 0.25) : f < 0.5 ? mix("#3B528B", "#21908C", (f - 0.25) / 0.25) : \
             f < 0.75 ? mix("#21908C", "#5DC863", (f - 0.5) / 0.25) : mix("#5DC863", "#FDE725", (f - 0.75) / 0.25)
hex2(s) = int("0x" . s)
channel(c, i) = hex2(c[2 * i:2 * i + 1])
mix(a, b, f) = sprintf("#%02X%02X%02X", int(channel(a, 1) + f * (channel(b, 1) - channel(a, 1))), \
                      int(channel(a, 2) + f * (channel(b, 2) - channel(a, 2))), \
                      int(channel(a, 3) + f * (channel(b, 3) - channel(a, 3))))
# g as the paper writes it: 1e-07 -> "10^{-7}", 2e-06 -> "2x10^{-6}".
g_exponent(g) = floor(log10(g) + 1e-9)
g_mantissa(g) = g / 10.0**g_exponent(g)
g_label(g) = (abs(g_mantissa(g) - 1.0) < 1e-6 ? "" : sprintf("%.0f{/Symbol \264}", g_mantissa(g))) . sprintf("10^{%d}", g_exponent(g))
