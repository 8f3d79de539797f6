"""The design rules over what runs: eq. 18's companion, the full-loop rule (the loop linearised
by hand or at MuJoCo's tick, its poles, the settled contact kicked with every relay in place),
the verdicts and searches, the arm's rule, and what ``hydromj design`` prints."""
