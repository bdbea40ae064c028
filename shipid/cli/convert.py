"""``shipid convert``: a campaign folder to one HDF5 file, or an HDF5 campaign to a folder."""
from __future__ import annotations

import json

from shipid.cli.common import RAW

HELP = """Convert a campaign between its two forms (docs/campaign-format.md): a folder (vessel.json with
runs.csv + timeseries.csv and/or static.csv) and one HDF5 file (vessel.json's content as root attributes,
a 'runs' group with one 'timeseries/<run>' group per run, and/or a 'static' group).

The tables are carried over as the files hold them (same columns, same units, same numbers, bit for bit;
no accelerations are derived and nothing is converted to SI), so `shipid fit` reads the same campaign
from either form.  The source is validated first (a bad campaign exits with status 2, naming the file,
run, row and column); the output is read back and compared with the source before it is moved into place,
so a failure leaves nothing behind.  An existing output is refused unless --overwrite; --overwrite
replaces a folder only when it holds nothing but campaign files.

The form of the output follows its name: NAME.h5 (or .hdf5, .hdf) is an HDF5 file, anything else a folder;
--to says it explicitly (and must agree with the name).

examples:
  shipid convert datasets/container_son_nomoto -o container_son_nomoto.h5
  shipid convert datasets/kvlcc2_static -o kvlcc2_static.h5 --overwrite
  shipid convert campaign.h5 --to folder -o campaign_folder
"""


def register(sub):
    p = sub.add_parser("convert", help="convert a campaign folder to one HDF5 file (or back)", description=HELP,
                       formatter_class=RAW)
    p.add_argument("campaign", help="campaign folder or HDF5 file to convert")
    p.add_argument("-o", "--output", required=True,
                   help="the converted campaign: NAME.h5 (HDF5) or a folder name")
    p.add_argument("--to", choices=["hdf5", "folder"], default=None,
                   help="the output's form (default: from the output's name, .h5 = hdf5)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from shipid.data.write import convert_campaign

    target, campaign = convert_campaign(args.campaign, args.output, to=args.to, overwrite=args.overwrite)
    form = "folder" if target.is_dir() else "hdf5"
    summary = {"source": str(args.campaign), "output": str(target), "form": form, "runs": int(len(campaign.runs)),
               "samples": int(len(campaign.samples)), "dofs": list(campaign.dofs), "verified": True}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"wrote {target} ({form}): {summary['runs']} runs, {summary['samples']} samples, "
              f"{len(campaign.dofs)} DOF ({', '.join(campaign.dofs)}); read back and identical to {args.campaign}")
    return 0
