"""Reference for tests/corpus/good/ccd_three_blocks.csv: a two-factor central composite design
run in three blocks (two half-cube blocks and the axial block, each with two centre points),
quadratic model with treatment-coded blocks (first block the reference), fitted by statsmodels
OLS. `python3 ccd_three_blocks.py` prints the numbers the mrlab test asserts."""
import pandas as pd
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm

d = pd.read_csv(__file__.replace(".py", ".csv"))
m = smf.ols("y ~ C(block) + x1 + x2 + x1:x2 + I(x1**2) + I(x2**2)", data=d).fit()
print("df_resid", m.df_resid)
for k, v in m.params.items():
    print(f"{k:16s} {v:.10f} {m.bse[k]:.10f}")
print("r2", f"{m.rsquared:.10f}", "sse", f"{m.ssr:.10f}")
