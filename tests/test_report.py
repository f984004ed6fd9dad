"""The tables' numbers in the units engineers read (rockdyn.tables), no YADE."""
from rockdyn.tables import markdown, show


def test_numbers_in_display_units():
    assert show(2.18892e10, "Pa") == "21.89 GPa"
    assert show(1.02e6, "Pa") == "1.02 MPa"
    assert show(3048.2, "m/s") == "3048 m/s"
    assert show(-0.0123, "%") == "-1.23 %"
    table = markdown(["property", "paper", "rockdyn", "deviation (%)"], [["UCS (Pa)", 3.0e7, 3.2e7, 0.0667]])
    assert "| property | paper | rockdyn | deviation (%) |" in table and "| UCS (MPa) | 30 | 32 | +6.67 |" in table
    table = markdown(["case", "peak (Pa)", "slope E' (Pa)", "broken bonds"], [["ucs", 3.648e7, 2.149e10, 585]])
    assert "| case | peak (MPa) | slope E' (GPa) | broken bonds |" in table and "| ucs | 36.48 | 21.49 | 585 |" in table
    assert show(20.0, "Hz") == "20 Hz" and show(0.005, "%") == "+0.5 %"          # an exact input keeps its short form
    assert show(-1.15e-5, "%") == "-0.001 %" and show(16000074.6, "Pa") == "16.00 MPa"
