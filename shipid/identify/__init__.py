"""Estimators, fit results, diagnostics and cross-validation."""
from shipid.identify.estimators import (ESTIMATOR_NAMES, ESTIMATORS, OLS, AutoLS, ConstrainedLS, Estimator, Ridge,
                                        conic_solvers, default_estimator, make_estimator)
from shipid.identify.fit import fit_model
from shipid.identify.nonlinear import NonlinearLS
from shipid.identify.result import Coefficient, FitResult

__all__ = ["Estimator", "OLS", "Ridge", "ConstrainedLS", "AutoLS", "NonlinearLS", "ESTIMATORS", "ESTIMATOR_NAMES",
           "make_estimator", "default_estimator", "conic_solvers", "fit_model", "FitResult", "Coefficient"]
