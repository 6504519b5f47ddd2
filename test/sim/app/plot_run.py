#!/usr/bin/env python3
"""Plots of one locopush_sim run (placeholder; replaced below)."""
