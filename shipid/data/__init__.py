"""PMM campaigns: reading (CSV folder or HDF5), validation, derived accelerations, prime system."""
from shipid.data.campaign import Campaign, Particulars, TEST_TYPES
from shipid.data.read import read_campaign
from shipid.data.write import write_campaign_csv, write_campaign_hdf5

__all__ = ["Campaign", "Particulars", "TEST_TYPES", "read_campaign", "write_campaign_csv", "write_campaign_hdf5"]
