"""The thesis's figures and tables (fig5, Tables 2, 4, 9) reproduced, reported and plotted."""
