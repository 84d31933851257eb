"""Tests of bench report: load, aggregate, render on fabricated run folders."""
